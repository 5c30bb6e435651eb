"""Self-contained HTML reports of railwear results folders.

:func:`build_report` reads a results folder (contact study, mileage prediction, optimisation, stability,
simulation, or a folder of such folders such as ``results/demo``) and writes ``report.html`` into it: one
file with the figures embedded, inline CSS and no JavaScript, to open in a browser without a server.
"""

from railwear.report.html import REFERENCES, build_report, detect_kind, render_report

__all__ = ["REFERENCES", "build_report", "detect_kind", "render_report"]
