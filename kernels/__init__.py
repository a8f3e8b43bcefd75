"""Faster forms of the in-process flight, for campaigns and benchmarks (docs/performance.md,
"Design for issue 21: measured"): an ensemble kernel that flies many draws at once
(``ensemble``), and the scalar core compiled by mypyc (``compiled``). Both are checked against
the scalar definitions in autopilot/core and sitl, which stay the source of truth.
"""
