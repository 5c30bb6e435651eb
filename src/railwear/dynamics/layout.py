"""Layouts of the arrays the compiled dynamics kernels share with Python: the one definition of each.

* the model parameter vector ``P`` (:data:`PARAMETERS`, filled by :func:`railwear.dynamics.equations.pack`);
* the rows of the force curves (:data:`CURVES`) and of the sampled line;
* the compact per-wheel contact table the right-hand side interpolates (:data:`DYN_COLUMNS`, built
  from the contact table by :func:`railwear.dynamics.equations.compact_table` from the same entries);
* the per-wheel diagnostics (:data:`DIAG_NAMES`) and the per-wheel inputs of the Rosenbrock Jacobian;
* the status codes of the integrators.

Each index constant is defined once, by the call that also names it, so that the description tables
and the constants cannot drift apart; tests/unit/test_layouts.py checks the rest (every parameter filled
by ``pack``, every column of the compact table equal to its source).
"""

from __future__ import annotations

from railwear.contact.creep import MAX_CREEP_PARAMETERS
from railwear.contact.layout import (FLANGE, LV_A, LV_B, LV_N, N_APPROACH_LEVELS, N_LEVEL_QUANTITIES, PATCH, QUANTITY,
                                     TREAD)


class _Layout:
    """Hands out consecutive indices and records what each one holds."""

    def __init__(self):
        self.entries = []

    def __call__(self, *entry, count: int = 1) -> int:
        first = len(self.entries)
        for i in range(count):
            self.entries.append(entry if count == 1 else (f"{entry[0]} {i}",) + entry[1:])
        return first


# ---------------------------------------------------------------- model parameters P
_p = _Layout()
M_C = _p("car body mass [kg]")
I_C = _p("car body yaw inertia [kg m^2]")
M_B = _p("bogie frame mass [kg]")
I_B = _p("bogie frame yaw inertia [kg m^2]")
M_W = _p("wheelset mass [kg]")
I_WZ = _p("wheelset yaw inertia [kg m^2]")
I_WY = _p("wheelset spin inertia [kg m^2]")
A_C = _p("bogie semi-spacing [m]")
A_B = _p("wheelbase semi-spacing [m]")
D_P = _p("primary suspension lateral semi-spacing [m]")
D_S = _p("secondary suspension lateral semi-spacing [m]")
R0 = _p("nominal wheel radius [m]")
C_PX0 = _p("primary longitudinal damping, axlebox (2 i + side) [N s/m]", count=8)
C_PY0 = _p("primary lateral damping, axlebox (2 i + side) [N s/m]", count=8)
C_SY = _p("secondary lateral damping [N s/m]")
C_SX = _p("secondary longitudinal damping [N s/m]")
K_YAW = _p("secondary yaw stiffness [N m/rad]")
C_YAW = _p("yaw damper damping [N s/m]")
M_T = _p("track mass per wheel [kg]")
K_T = _p("track lateral stiffness per wheel [N/m]")
C_T = _p("track lateral damping per wheel [N s/m]")
MU = _p("tread friction coefficient [-]")
MU_F = _p("flange friction coefficient [-]")
E_MOD = _p("Young's modulus [Pa]")
NU = _p("Poisson's ratio [-]")
G_MOD = _p("shear modulus [Pa]")
Q0 = _p("static wheel load [N]")
H_COG = _p("height of the centre of gravity [m]")
B0 = _p("half the spacing of the rails' load points [m]")
TAB_Y0 = _p("contact table: first lateral shift [m]")
TAB_DY = _p("contact table: lateral shift step [m]")
TAB_PSI0 = _p("contact table: first yaw angle [rad]")
TAB_DPSI = _p("contact table: yaw angle step [rad]")
LINE_S0 = _p("sampled line: first distance [m]")
LINE_DS = _p("sampled line: spacing [m]")
IRR_S0 = _p("irregularity: first distance [m]")
IRR_DS = _p("irregularity: spacing [m]")
V_REG = _p("sliding speed below which flange friction is regularised [m/s]")
CLIMB_LIMIT = _p("flange penetration counted as flange climb [m]")
GRAVITY = _p("gravitational acceleration [m/s^2]")
TOTAL_MASS = _p("total vehicle mass [kg]")
CREEP_MODEL = _p("creep model id (railwear.contact.creep.CREEP_MODELS) [-]")
CREEP_PARAM0 = _p("creep model parameter (the model's order and units; 0 where unused)", count=MAX_CREEP_PARAMETERS)
NORMAL_MODEL = _p("normal contact model id (railwear.contact.layout.NORMAL_MODELS) [-]")
#: Kalker's C11, C22, C23 on a uniform grid of ln(a/b) from -ln 10 to ln 10 (interleaved per point), for
#: the non-Hertzian patches whose a/b the right-hand side knows only at run time.
N_KALKER_POINTS = 81
KALKER_LN_RATIO = 2.302585092994046  # ln 10: the grid's half range, Kalker's table spans a/b = 0.1 .. 10
KALKER0 = _p("Kalker C11, C22, C23 at ln(a/b) = -ln 10 + 2 ln 10 i / 80, point i [-]", count=3 * N_KALKER_POINTS)
# the spatial model's (railwear.dynamics.equations, "Spatial model"); 0 where the vehicle has no vertical data
I_CX = _p("car body roll inertia [kg m^2]")
I_CY = _p("car body pitch inertia [kg m^2]")
I_BX = _p("bogie frame roll inertia [kg m^2]")
I_BY = _p("bogie frame pitch inertia [kg m^2]")
K_PZ = _p("primary vertical stiffness per axlebox [N/m]")
C_PZ = _p("primary vertical damping per axlebox [N s/m]")
K_SZ = _p("secondary vertical stiffness per bogie side [N/m]")
C_SZ = _p("secondary vertical damping per bogie side [N s/m]")
K_ARB = _p("anti-roll bar stiffness per bogie [N m/rad]")
H_C = _p("car body centre of gravity above the rail [m]")
H_BF = _p("bogie frame centre of gravity above the rail [m]")
H_S = _p("secondary suspension above the rail [m]")
H_P = _p("primary suspension above the rail [m]")
PARAMETERS = tuple(name for name, in _p.entries)
N_PARAMS = len(PARAMETERS)

# ---------------------------------------------------------------- force-curve rows
_c = _Layout()
CURVE_PX0 = _c("primary longitudinal, axlebox (2 i + side)", count=8)
CURVE_PY0 = _c("primary lateral, axlebox (2 i + side)", count=8)
CURVE_SY = _c("secondary lateral")
CURVE_SX = _c("secondary longitudinal")
CURVE_BUMP = _c("lateral bump stop")
CURVES = tuple(name for name, in _c.entries)
N_CURVES = len(CURVES)

# ---------------------------------------------------------------- sampled-line rows
_l = _Layout()
L_KAPPA = _l("curvature [1/m]")
L_DKAPPA = _l("derivative of the curvature along the line [1/m^2]")
L_CANT = _l("sin(cant angle) = D / b [-]")
L_SPEED = _l("speed [m/s]")
LINE_ROWS = tuple(name for name, in _l.entries)

# ---------------------------------------------------------------- compact per-wheel contact table
# Each column: (name, source array, region, index in the source, transform). Angles are stored as cosine
# and sine so the step loop needs no trigonometry; only what the equations use is kept (the tread gap is
# 0 by construction of a tread-supported table and is left out).
_t = _Layout()
T_R = _t("tread rolling radius [m]", "values", TREAD, QUANTITY["rolling_radius"], None)
T_COS = _t("tread cos(contact angle) [-]", "values", TREAD, QUANTITY["contact_angle"], "cos")
T_SIN = _t("tread sin(contact angle) [-]", "values", TREAD, QUANTITY["contact_angle"], "sin")
T_Y = _t("tread lateral contact position [m]", "values", TREAD, QUANTITY["lateral_position"], None)
T_X = _t("tread longitudinal contact position [m]", "values", TREAD, QUANTITY["longitudinal_position"], None)
T_WY = _t("tread contact position on the wheel [m]", "values", TREAD, QUANTITY["wheel_y"], None)
T_AB = _t("tread curvature sum A + B [1/m]", "patch", TREAD, PATCH["curvature_sum"], None)
T_M = _t("tread Hertz m [-]", "patch", TREAD, PATCH["hertz_m"], None)
T_N = _t("tread Hertz n [-]", "patch", TREAD, PATCH["hertz_n"], None)
T_C11 = _t("tread C11 [-]", "patch", TREAD, PATCH["c11"], None)
T_C22 = _t("tread C22 [-]", "patch", TREAD, PATCH["c22"], None)
T_C23 = _t("tread C23 [-]", "patch", TREAD, PATCH["c23"], None)
F_GAP = _t("flange gap normal to its contact plane [m]", "values", FLANGE, QUANTITY["normal_gap"], None)
F_R = _t("flange rolling radius [m]", "values", FLANGE, QUANTITY["rolling_radius"], None)
F_COS = _t("flange cos(contact angle) [-]", "values", FLANGE, QUANTITY["contact_angle"], "cos")
F_SIN = _t("flange sin(contact angle) [-]", "values", FLANGE, QUANTITY["contact_angle"], "sin")
F_Y = _t("flange lateral contact position [m]", "values", FLANGE, QUANTITY["lateral_position"], None)
F_X = _t("flange longitudinal contact position [m]", "values", FLANGE, QUANTITY["longitudinal_position"], None)
F_WY = _t("flange contact position on the wheel [m]", "values", FLANGE, QUANTITY["wheel_y"], None)
F_AB = _t("flange curvature sum A + B [1/m]", "patch", FLANGE, PATCH["curvature_sum"], None)
F_N = _t("flange Hertz n [-]", "patch", FLANGE, PATCH["hertz_n"], None)
F_CHI = _t("flange approach coefficient chi [m N^-2/3]", "patch", FLANGE, PATCH["approach"], None)
F_M = _t("flange Hertz m [-]", "patch", FLANGE, PATCH["hertz_m"], None)
T_CHI = _t("tread approach coefficient chi [m N^-2/3]", "patch", TREAD, PATCH["approach"], None)
DYN_COLUMNS = tuple(_t.entries)
N_DYN = len(DYN_COLUMNS)
#: With the non-Hertzian normal model the compact table carries, after its N_DYN columns, each region's
#: patch curve (ContactTable.patch_levels): column LEVEL0 + (region * N_LEVEL_QUANTITIES + quantity) *
#: N_APPROACH_LEVELS + level.
LEVEL0 = N_DYN
N_LEVEL_COLUMNS = 2 * N_LEVEL_QUANTITIES * N_APPROACH_LEVELS


def level_column(region: int, quantity: int, level: int = 0) -> int:
    """Column of the compact table holding ``quantity`` (LV_*) of ``region``'s patch curve at ``level``."""
    return LEVEL0 + (region * N_LEVEL_QUANTITIES + quantity) * N_APPROACH_LEVELS + level


T_LN = level_column(TREAD, LV_N)
T_LA = level_column(TREAD, LV_A)
T_LB = level_column(TREAD, LV_B)
F_LN = level_column(FLANGE, LV_N)
F_LA = level_column(FLANGE, LV_A)
F_LB = level_column(FLANGE, LV_B)

# ---------------------------------------------------------------- per-wheel diagnostics (8 wheels: 2 i + side)
_d = _Layout()
D_NT = _d("tread normal force [N]", "tread_normal")
D_FX = _d("tread longitudinal creep force [N]", "tread_fx")
D_FY = _d("tread lateral creep force [N]", "tread_fy")
D_GX = _d("longitudinal creepage [-]", "creep_x")
D_GY = _d("lateral creepage [-]", "creep_y")
D_PHI = _d("spin creepage [1/m]", "spin")
D_A = _d("contact semi-axis a (rolling) [m]", "semi_axis_a")
D_B = _d("contact semi-axis b (lateral) [m]", "semi_axis_b")
D_WY = _d("tread contact position on the wheel [m]", "tread_wheel_y")
D_NF = _d("flange normal force [N]", "flange_normal")
D_FS = _d("flange sliding force [N]", "flange_sliding_force")
D_VS = _d("flange sliding speed [m/s]", "flange_sliding_speed")
D_WYF = _d("flange contact position on the wheel [m]", "flange_wheel_y")
D_Y = _d("lateral force on the rail Y [N]", "lateral_force")
D_Q = _d("vertical wheel load Q [N]", "vertical_load")
D_PEN = _d("flange penetration [m]", "flange_penetration")
D_R = _d("rolling radius [m]", "rolling_radius")
D_ANG = _d("contact angle [rad]", "contact_angle")
D_BF = _d("flange contact semi-axis b [m]", "flange_semi_axis_b")
D_MZ = _d("spin creep moment [N m]", "spin_moment")
D_ANGF = _d("flange contact angle [rad]", "flange_angle")
D_AF = _d("flange contact semi-axis a [m]", "flange_semi_axis_a")
D_DT = _d("tread normal approach [m]", "tread_approach")
D_DF = _d("flange normal approach, 0 without contact [m]", "flange_approach")
D_TY = _d("wheelset lateral shift on the rails, the contact table's y [m]", "table_shift")
D_TPSI = _d("wheelset yaw angle, the contact table's psi [rad]", "table_yaw")
#: (column label with unit, short name) of each diagnostic, in index order.
DIAG_NAMES = tuple(_d.entries)
N_DIAG = len(DIAG_NAMES)
#: Index of each diagnostic by short name.
D = {short: i for i, (_, short) in enumerate(DIAG_NAMES)}

# ---------------------------------------------------------------- irregularity rows
_r = _Layout()
IRR_Y_RIGHT = _r("lateral irregularity of the right rail [m]")
IRR_Y_LEFT = _r("lateral irregularity of the left rail [m]")
IRR_Z_RIGHT = _r("vertical irregularity of the right rail [m], positive downwards (spatial model)")
IRR_Z_LEFT = _r("vertical irregularity of the left rail [m], positive downwards (spatial model)")
IRR_ZZ_RIGHT = _r("second derivative along the track of the right rail's vertical irregularity [1/m]")
IRR_ZZ_LEFT = _r("second derivative along the track of the left rail's vertical irregularity [1/m]")
IRREGULARITY_ROWS = tuple(name for name, in _r.entries)

# ---------------------------------------------------------------- per-wheel inputs of the Rosenbrock Jacobian
_j = _Layout()
J_F11 = _j("longitudinal creep damping eps f11 / V [N s/m]")
J_F22 = _j("lateral creep damping eps f22 / V [N s/m]")
J_F23 = _j("spin-lateral creep damping eps f23 / V [N s]")
J_D = _j("lateral lever of the contact point d [m]")
J_R = _j("rolling radius r [m]")
J_X = _j("longitudinal contact position x_c [m]")
J_COS = _j("cos(contact angle) [-]")
J_PEN = _j("flange penetration [m] (negative: the gap still open)")
J_KF = _j("flange contact's lateral stiffness between the wheelset and its track mass [N/m]")
J_CF = _j("flange friction's lateral damping between the wheelset and its track mass [N s/m]")
JACOBIAN_INPUTS = tuple(name for name, in _j.entries)
N_JAC = len(JACOBIAN_INPUTS)

# ---------------------------------------------------------------- integrator status
STATUS_OK, STATUS_OUTSIDE_TABLE, STATUS_FLANGE_CLIMB, STATUS_DIVERGED, STATUS_LINE_END = range(5)
