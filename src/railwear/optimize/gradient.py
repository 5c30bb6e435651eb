"""The method of gradients with bounds: projected steepest ascent with forward differences.

The seed (Szabo, Sostarics, Zobory, §4) finds the optimum stiffnesses "by a procedure based on the
gradient method ... which requires the calculation of the functional values in relatively few points";
each value is a whole mileage prediction. This is such a procedure, written for expensive, slightly noisy
objectives of a few bounded variables:

* **Scaling.** Every variable is mapped to u in [0, 1] over its bounds, so that steps and differences are
  fractions of the ranges (1-10 kN/mm and 0.1-1.0 mm alike).
* **Gradient.** Forward differences with step ``fd_step`` in u (default 0.05 of the range); at an upper
  bound the difference is taken backwards, so no evaluation ever leaves the box. The step is large
  against the objective's round-off noise (the wear loop amplifies 1e-9 to about 1 % of mileage, see
  docs/optimize.md) and small against the scale on which the mileage bends. All n differences of one
  gradient are independent and are evaluated as one batch (in parallel). On a noisy objective (``noise``
  > 0) a difference within the noise level says nothing about the slope: it is taken again over twice
  the interval, as one batch for all such variables, up to ``fd_step_max``. A forward-difference
  interval must make the difference several times the noise (Gill, Murray, Saunders & Wright, SIAM J.
  Sci. Stat. Comput. 4 (1983) 310-321; More & Wild, ACM TOMS 38 (2012) 19); only a difference still
  within the noise over ``fd_step_max`` counts as zero.
* **Projection.** Components of the gradient that push against an active bound are dropped; the ascent
  direction is the unit vector of what is left, and every trial point is projected onto the box
  (Bertsekas, Nonlinear Programming, 2nd ed. 1999, §2.3, projection arc).
* **Step length.** Two trial step lengths a and a/2 along the projection arc are evaluated as one batch
  (in parallel); the better one is accepted if it satisfies Armijo's sufficient-ascent condition
  f(u_new) >= f(u) + c g.(u_new - u) with c = 1e-4 (Nocedal & Wright, Numerical Optimization, 2nd ed.
  2006, eq. 3.4), raised by the noise level. If neither does (or neither is feasible), a is divided by 4
  and the next pair is tried. After an accepted full step a doubles (up to ``max_step``), after an
  accepted half step it stays halved.
* **Noise.** A mileage is a noisy function of the design (profiles evolve through contact jumps; the
  scatter is measured in docs/optimize.md). Differences no larger than ``noise`` count as zero, and a
  step must gain more than ``noise``: the method stops on a plateau instead of chasing the scatter.
* **Stopping.** (a) the projected gradient vanishes (every free component below ``gradient_tolerance``
  per unit of u: the optimum is on the bounds or flat); (b) no acceptable step longer than ``min_step``;
  (c) ``max_iterations`` or ``max_evaluations`` reached. The reason is reported.
* **Constraints.** An evaluation may be infeasible (an unstable design): it is recorded, never used as
  an ascent step, and a difference that lands on it is taken from the other side instead.

The batches do not depend on the number of workers (always the n differences, always two trial
lengths), so the path is the same on one process or on a cluster.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from railwear.errors import ConfigError

ARMIJO = 1e-4


@dataclass
class Evaluation:
    """One objective value: the design (in the variables' units), the value and whether it is feasible."""

    x: np.ndarray
    value: float | None
    feasible: bool
    purpose: str
    iteration: int
    info: dict = field(default_factory=dict)


@dataclass
class GradientResult:
    """Path and outcome of `maximize`."""

    x: np.ndarray                   # best feasible design found
    value: float                    # its objective value
    x_start: np.ndarray
    value_start: float
    path: list                      # accepted designs in order, start first
    evaluations: list               # every Evaluation in the order evaluated
    iterations: int
    reason: str
    gradients: list                 # per iteration: gradient in u [objective units per unit of u]


def check_bounds(names, lower, upper, start) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bounds and start as arrays, or a ConfigError naming the variable and its values."""
    lower, upper, start = (np.asarray(a, dtype=float).ravel() for a in (lower, upper, start))
    n = len(names)
    for label, a in (("lower", lower), ("upper", upper), ("start", start)):
        if a.size != n:
            raise ConfigError(f"{label} has {a.size} values for {n} design variables ({', '.join(names)})")
        if not np.all(np.isfinite(a)):
            raise ConfigError(f"{label} = {a.tolist()} must be finite numbers")
    for i, name in enumerate(names):
        if not lower[i] < upper[i]:
            raise ConfigError(f"design variable {name}: lower bound {lower[i]:g} must be below the upper bound "
                              f"{upper[i]:g}")
        if not lower[i] <= start[i] <= upper[i]:
            raise ConfigError(f"design variable {name}: start {start[i]:g} is outside the bounds "
                              f"{lower[i]:g}..{upper[i]:g}")
    return lower, upper, start


def infeasible_start(names, start, reason: str) -> ConfigError:
    """The error of a study whose start design is infeasible, naming the design and why."""
    return ConfigError(f"the start design {dict(zip(names, np.asarray(start, dtype=float).tolist()))} is infeasible "
                       f"({reason or 'no value'}); choose a feasible start")


def maximize(evaluate, names, lower, upper, start, *, fd_step: float = 0.05, fd_step_max: float | None = None,
             initial_step: float = 0.25,
             min_step: float = 0.05, max_step: float = 0.5, noise: float = 0.0, gradient_tolerance: float = 1e-6,
             max_iterations: int = 8, max_evaluations: int = 40, callback=None) -> GradientResult:
    """Maximise ``f(x)`` over the box ``lower <= x <= upper`` by the method of gradients (module docstring).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(list_of_x, purposes, iteration) -> list of (value or None, feasible, info)``: the
        objective at a batch of designs (in the variables' own units), evaluated together (in parallel).
    names : sequence of str
        Names of the design variables (for messages).
    lower, upper, start : array_like
        Bounds and starting design, in the variables' units.
    fd_step, initial_step, min_step, max_step : float
        Difference step, first, smallest and largest step length, as fractions of the ranges.
    fd_step_max : float, optional
        Largest difference step [fraction of the range] to which a difference within ``noise`` is widened
        (doubling); default ``fd_step`` (no widening). Used only where ``noise`` > 0.
    noise : float
        Changes of the objective up to this size are noise [objective units]: a difference within it
        gives a zero gradient component, and a step must gain more than it to be accepted.
    gradient_tolerance : float
        Stop when no free component of the gradient in u exceeds this [objective units].
    max_iterations, max_evaluations : int
    callback : callable, optional
        ``callback(iteration, x, value)`` after every accepted step.
    """
    lower, upper, start = check_bounds(names, lower, upper, start)
    for label, v, lo, hi in (("fd_step", fd_step, 1e-9, 0.5), ("initial_step", initial_step, 1e-9, 1.0),
                             ("min_step", min_step, 1e-12, 0.5), ("max_step", max_step, 1e-9, 1.0),
                             ("noise", noise, 0.0, 10.0)):
        if not lo <= v <= hi:
            raise ConfigError(f"{label}={v!r} is outside the allowed {lo:g}..{hi:g} (fraction of the range)")
    span = upper - lower
    to_x = lambda u: lower + np.clip(u, 0.0, 1.0) * span  # noqa: E731
    evaluations: list[Evaluation] = []

    fd_step_max = fd_step if fd_step_max is None else fd_step_max
    if not (np.isfinite(fd_step_max) and fd_step <= fd_step_max <= 0.5):
        raise ConfigError(f"fd_step_max={fd_step_max!r} is not allowed: it must lie between fd_step={fd_step!r} "
                          "and 0.5 of the range")

    def run(us, purposes, iteration):
        xs = [to_x(u) for u in us]
        out = evaluate(xs, purposes, iteration)
        batch = [Evaluation(x, value, bool(feasible), p, iteration, dict(info))
                 for x, (value, feasible, info), p in zip(xs, out, purposes)]
        evaluations.extend(batch)
        return batch

    u = (start - lower) / span
    first = run([u], ["start"], 0)[0]
    if not first.feasible or first.value is None:
        raise infeasible_start(names, start, first.info.get("reason", ""))
    f = first.value
    path, gradients = [start.copy()], []
    step = float(initial_step)
    reason = f"{max_iterations} iterations reached"
    n = len(names)
    for iteration in range(1, max_iterations + 1):
        if len(evaluations) + n > max_evaluations:
            reason = f"{max_evaluations} evaluations reached"
            break
        # ---- gradient by forward differences (backwards at an upper bound)
        h = np.where(u + fd_step <= 1.0 + 1e-12, fd_step, -fd_step)
        points = [u + h[i] * np.eye(n)[i] for i in range(n)]
        diffs = run(points, [f"gradient d{names[i]}" for i in range(n)], iteration)
        g = np.zeros(n)
        retry = [i for i, e in enumerate(diffs) if not e.feasible or e.value is None]
        if retry:  # a difference on an infeasible design: take it from the other side
            flipped = run([u - h[i] * np.eye(n)[i] for i in retry],
                          [f"gradient d{names[i]} (other side)" for i in retry], iteration)
            for i, e in zip(retry, flipped):
                diffs[i] = e
                h[i] = -h[i]
        # a difference within the noise level: again over twice the interval, up to fd_step_max
        settled = set()
        while noise > 0:
            grow = []
            for i, e in enumerate(diffs):
                wider = 2 * abs(h[i])
                if (i in settled or not (e.feasible and e.value is not None) or abs(e.value - f) > noise
                        or wider > fd_step_max + 1e-12):
                    continue
                if u[i] + wider <= 1.0 + 1e-12:
                    grow.append((i, wider))
                elif u[i] - wider >= -1e-12:
                    grow.append((i, -wider))
            if not grow or len(evaluations) + len(grow) > max_evaluations:
                break
            widened = run([u + hi * np.eye(n)[i] for i, hi in grow],
                          [f"gradient d{names[i]} over {abs(hi):.3g}" for i, hi in grow], iteration)
            for (i, hi), e in zip(grow, widened):
                if e.feasible and e.value is not None:
                    diffs[i], h[i] = e, hi
                else:  # an infeasible design on the wider interval: keep the narrower difference
                    settled.add(i)
        for i, e in enumerate(diffs):
            if e.feasible and e.value is not None and abs(e.value - f) > noise:
                g[i] = (e.value - f) / h[i]
        gradients.append(g.copy())
        free = g.copy()
        free[(u <= 1e-12) & (g < 0)] = 0.0
        free[(u >= 1 - 1e-12) & (g > 0)] = 0.0
        if np.max(np.abs(free)) <= gradient_tolerance:
            reason = ("projected gradient vanishes (optimum on the bounds, or every free difference within "
                      "the noise level)")
            break
        direction = free / np.linalg.norm(free)
        # ---- step length: pairs (a, a/2) along the projection arc, Armijo's condition
        accepted = None
        while step >= min_step:
            if len(evaluations) + 2 > max_evaluations:
                break
            trials = [np.clip(u + a * direction, 0.0, 1.0) for a in (step, step / 2)]
            if np.max(np.abs(trials[0] - u)) <= 1e-12:
                break
            batch = run(trials, [f"step {step:.4g}", f"step {step / 2:.4g}"], iteration)
            good = [(e.value, k) for k, e in enumerate(batch) if e.feasible and e.value is not None
                    and e.value >= f + ARMIJO * float(g @ (trials[k] - u)) + noise]
            if good:
                value, k = max(good)
                accepted = (trials[k], value)
                step = min(max_step, 2 * step) if k == 0 else step / 2
                break
            step /= 4
        if accepted is None:
            reason = (f"{max_evaluations} evaluations reached" if len(evaluations) + 2 > max_evaluations
                      else f"no ascent step longer than {min_step:g} of the range")
            break
        u, f = accepted
        path.append(to_x(u))
        if callback:
            callback(iteration, to_x(u), f)
    return GradientResult(to_x(u), f, start, first.value, path, evaluations, len(gradients), reason, gradients)
