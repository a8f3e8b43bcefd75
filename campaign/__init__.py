"""Monte Carlo campaigns of in-process runs on Dask.

Importing the package chooses the form of the core its runs fly, before any of it is imported
(``kernels.chosen``: the compiled build when one of these sources exists for this Python, the
pure modules otherwise or with ``AUV_COMPILED=0``). A local cluster's workers are given the
same choice (``campaign.engine``); every worker says which form it runs, and its reference
digest must equal this process's whatever the form.
"""

import kernels.chosen  # noqa: F401
