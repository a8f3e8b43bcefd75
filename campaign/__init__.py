"""Monte Carlo campaigns of in-process runs on Dask.

Importing the package chooses the form of the core its runs fly, before any of it is imported:
the compiled build ``AUV_COMPILED`` names, else the pure modules (``kernels.compiled``). A
local cluster's workers are given the build there is (``campaign.engine``); every worker says
which form it runs, and its reference digest must equal this process's whatever the form.
"""

from kernels import compiled

compiled.activate()
