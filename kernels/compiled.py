"""The scalar core compiled by mypyc, beside the pure modules: same source, native code.

``build`` compiles ``MODULES`` from the repository's own files into a directory of its own
(``build/compiled`` by default), never next to the sources, so the pure modules stay what an
install without a compiler imports, and records the sources' digest beside it. ``activate``
puts a finder for that directory's modules in front of the import system before the modules
are first imported, if the build is for this Python and of these sources (a build older than
an edit would fly other code than the source says); otherwise the pure modules are imported.
``select`` is the entry points' choice: the compiled modules whenever such a build exists,
``AUV_COMPILED=0`` for the pure ones; it returns the line that says which form runs.
``loaded`` says which form of each module runs. Needs mypy (which brings mypyc) and a C
compiler only to build.
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_DIR = ROOT / "build" / "compiled"
ENV_VAR = "AUV_COMPILED"
"""A build directory (or 1 for ``DEFAULT_DIR``) selects the compiled modules; 0 the pure ones
(``select``: the default build when there is one)."""
DIGEST_FILE = "sources.sha256"
"""In a build directory: the digest of the sources it was compiled from."""

GROUP = "auv_compiled"
"""The name of the build's shared library (mypyc's group)."""

MODULES = (
    "auvlink.geo",
    "autopilot.core.observer",
    "autopilot.core.ladrc",
    "autopilot.core.allocation",
    "autopilot.core.trajectory",
    "autopilot.core.pid",
    "autopilot.core.controller",
    "sitl.dynamics",
    "sitl.sensors",
    "sitl.closed_loop",
    "autopilot.core.thruster_monitor",
    "sitl.events",
    "autopilot.core.guidance.profile",
    "autopilot.core.guidance.paths",
    "autopilot.core.guidance.executor",
    "autopilot.core.guidance.heading",
    "campaign.metrics",
    "auvlink.nav_readings",
    "sitl.nav_sensors.cadence",
    "sitl.nav_sensors.normal",
    "sitl.nav_sensors.imu",
    "sitl.nav_sensors.compass",
    "sitl.nav_sensors.pressure",
    "sitl.nav_sensors.dvl",
    "sitl.nav_sensors.gps",
    "sitl.nav_sensors.usbl",
    "sitl.nav_sensors.schedule",
    "autopilot.core.navigation.covariance",
    "autopilot.core.navigation.heading",
    "autopilot.core.navigation.horizontal",
    "autopilot.core.navigation.vertical",
    "autopilot.core.navigation.gating",
    "autopilot.core.navigation.history",
    "autopilot.core.navigation.calibration",
    "autopilot.core.navigation.estimator",
    "autopilot.core.navigation.source",
    "sitl.nav_in_loop",
)
"""What is compiled: the in-process loop's hot path, the loop itself included, the legs of a
mission (guidance's executor, paths, profiles and heading plan: most of its time in the spiral
mission), a campaign run's figures, and the navigation in the loop (``nav="sensors"``): the
sensor models, the estimator and its source, and the readings between them, which travel as
MAVLink, never as JSON. Each group after the modules it imports. Not the bus records
(auvlink/records.py, auvlink/topics.py): orjson, which encodes them for the bus, crashes on a
compiled dataclass. Not the sensor faults (sitl/nav_sensors/faults.py): the scenario's player
copies them field by field through ``__slots__``, which a compiled class does not have. Not
the simulator's own records (sitl/nav_sensors/readings.py): its carriers share a stamp through
a base class whose ``reading`` each narrows, which mypyc refuses, and they are made a few times
a second."""


def source_of(module: str) -> Path:
    return ROOT / (module.replace(".", "/") + ".py")


def sources_digest(modules: tuple[str, ...] = MODULES) -> str:
    """SHA-256 over the names and contents of ``modules``' source files."""
    h = hashlib.sha256()
    for m in modules:
        h.update(m.encode() + b"\0" + source_of(m).read_bytes() + b"\0")
    return h.hexdigest()


def build(target: Path = DEFAULT_DIR, modules: tuple[str, ...] = MODULES) -> None:
    """Compile ``modules`` into ``target`` (a subprocess: mypyc's setup runs in a clean one)."""
    target.mkdir(parents=True, exist_ok=True)
    (target / DIGEST_FILE).unlink(missing_ok=True)
    digest = sources_digest(modules)
    sources = [str(source_of(m).relative_to(ROOT)) for m in modules]
    script = (
        "import sys\n"
        "from setuptools import setup\n"
        "from mypyc.build import mypycify\n"
        "setup(name='auv-compiled', packages=[],\n"
        "      ext_modules=mypycify(sys.argv[1:], opt_level='3', target_dir={!r},\n"
        "                           group_name={!r}),\n"
        "      script_args=['build_ext', '--build-lib', {!r}, '--build-temp', {!r}])\n"
    ).format(str(target / "c"), GROUP, str(target), str(target / "tmp"))
    env = {**os.environ, "MYPY_FORCE_COLOR": "0"}
    subprocess.run([sys.executable, "-c", script, *sources], cwd=ROOT, env=env, check=True)
    (target / DIGEST_FILE).write_text(digest + "\n")


def _library(target: Path) -> Path:
    return target / f"{GROUP}__mypyc{importlib.machinery.EXTENSION_SUFFIXES[0]}"


def loadable(target: Path = DEFAULT_DIR) -> bool:
    """Whether ``target`` holds a build this interpreter can load."""
    return _library(target).is_file()


def why_not(target: Path = DEFAULT_DIR) -> str | None:
    """Why the build in ``target`` cannot run here (None: it can). All or nothing: once one
    of ``MODULES`` is imported pure, the rest stay pure (a compiled class cannot derive from
    a pure one)."""
    imported = [m for m in MODULES if m in sys.modules and loaded()[m] == "pure"]
    if imported:
        return f"{imported[0]} was imported before the choice"
    return build_problem(target)


def build_problem(target: Path = DEFAULT_DIR) -> str | None:
    """What is wrong with the build in ``target`` for this Python and these sources (None:
    nothing)."""
    if not loadable(target):
        return f"no build for this Python in {target} (make compiled)"
    recorded = target / DIGEST_FILE
    if not recorded.is_file() or recorded.read_text().strip() != sources_digest():
        return f"the build in {target} is not of these sources (make compiled)"
    return None


class _BuildFinder(importlib.abc.MetaPathFinder):
    """Finds ``MODULES`` (and the group's shared library) in a build directory, ahead of the
    pure modules; nothing else. No package is imported and nothing goes on sys.path: a build
    folder on the path would stand in for a package that this project's installed finder
    provides (a namespace package of the build's folders, in a Dask worker)."""

    def __init__(self, target: Path) -> None:
        self.target = target

    def find_spec(
        self, name: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if name == f"{GROUP}__mypyc":
            base = self.target / name
        elif name in MODULES:
            base = self.target / name.replace(".", "/")
        else:
            return None
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            file = base.with_name(base.name + suffix)
            if file.is_file():
                return importlib.util.spec_from_file_location(name, file)
        return None


def activate(target: Path | None = None) -> bool:
    """Prefer the compiled modules in ``target`` (default: ``$AUV_COMPILED``, else nothing)
    for every module not yet imported; False, with nothing changed, if there is no such
    build or it is not of these sources (``why_not``). Call before the first import of
    ``MODULES``."""
    if target is None:
        chosen = os.environ.get(ENV_VAR, "")
        if chosen in ("", "0"):
            return False
        target = DEFAULT_DIR if chosen == "1" else Path(chosen)
    target = target.resolve()
    if why_not(target) is not None:
        return False
    if not any(isinstance(f, _BuildFinder) and f.target == target for f in sys.meta_path):
        sys.meta_path.insert(0, _BuildFinder(target))
    return True


def choice() -> tuple[Path | None, str]:
    """What ``select`` takes in this environment: ``$AUV_COMPILED`` if set (0: pure), else
    the default build when it can run. The build (None: pure) and what runs, for a start-up
    line: "compiled" or "pure" with the reason."""
    chosen = os.environ.get(ENV_VAR, "")
    if chosen == "0":
        return None, f"pure ({ENV_VAR}=0)"
    target = (DEFAULT_DIR if chosen in ("", "1") else Path(chosen)).resolve()
    reason = why_not(target)
    return (target, "compiled") if reason is None else (None, f"pure ({reason})")


def select() -> str:
    """Take ``choice`` for this process (before the core is imported); what runs."""
    target, runs = choice()
    if target is not None and not activate(target):
        return f"pure ({why_not(target)})"
    return runs


def choice_for_workers() -> str:
    """What ``ENV_VAR`` a campaign's local workers get: this process's, else ``DEFAULT_DIR``
    when the build there can run here (``build_problem``), else 0 (the pure modules)."""
    chosen = os.environ.get(ENV_VAR, "")
    if chosen:
        return chosen
    return str(DEFAULT_DIR) if build_problem(DEFAULT_DIR) is None else "0"


def loaded() -> dict[str, str]:
    """Each of ``MODULES`` already imported: "compiled" or "pure"."""
    suffixes = tuple(importlib.machinery.EXTENSION_SUFFIXES)
    out = {}
    for name in MODULES:
        module = sys.modules.get(name)
        if module is not None:
            out[name] = "compiled" if str(module.__file__).endswith(suffixes) else "pure"
    return out


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description="compile the scalar core with mypyc")
    ap.add_argument("--target", type=Path, default=DEFAULT_DIR)
    args = ap.parse_args()
    build(args.target)
    print(f"compiled {len(MODULES)} modules into {args.target}")


if __name__ == "__main__":
    main()
