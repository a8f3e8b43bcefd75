"""Importing this module chooses the core's form for the process: the compiled modules when a
build of these sources exists for this Python, the pure ones otherwise or with
``AUV_COMPILED=0`` (kernels.compiled.select). An entry point imports it before anything that
imports the core, and says ``RUNS`` in its start-up line.
"""

from kernels.compiled import select

RUNS = select()
"""What runs: "compiled", or "pure (the reason)"."""
