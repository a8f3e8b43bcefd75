"""The optional parts of the install (pyproject.toml's extras), and the one-line error of a
command that needs one that is not installed.

``pip install .`` brings the vehicle, the simulator and the ground station; ``[campaign]``
adds Dask, SciPy, pyarrow and tomli-w for ``campaign run`` and ``campaign report``, ``[plots]``
matplotlib for the figures of ``groundstation log plot|compare`` and ``campaign report``.
"""

from __future__ import annotations

import importlib.util

from auvlink.cli import UserError

DISTRIBUTION = "auv-ladrc-sitl"
EXTRA_OF = {
    "dask": "campaign",
    "distributed": "campaign",
    "scipy": "campaign",
    "pyarrow": "campaign",
    "tomli_w": "campaign",
    "matplotlib": "plots",
}
"""Optional top-level module -> the extra that installs it."""


class MissingExtraError(UserError):
    """A command needs a library of an extra that is not installed."""


def install_hint(extra: str) -> str:
    return f"pip install '{DISTRIBUTION}[{extra}]'"


def require(feature: str, *modules: str) -> None:
    """MissingExtraError, one line naming the feature, what is missing and the extras that
    bring it, unless every one of ``modules`` (keys of EXTRA_OF) is installed."""
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        extras = ",".join(sorted({EXTRA_OF[m] for m in missing}))
        are = "is" if len(missing) == 1 else "are"
        raise MissingExtraError(
            f"{feature} needs {', '.join(missing)}, which {are} not installed "
            f"({install_hint(extras)})"
        )
