"""The scalar core compiled by mypyc, beside the pure modules: same source, native code.

``build`` compiles ``MODULES`` from the repository's own files into a directory of its own
(``build/compiled`` by default), never next to the sources, so the pure modules stay what an
install without a compiler imports. ``activate`` puts that directory in front of each
package's search path before the modules are first imported; a module with no compiled form
there (or a build for another Python) is imported pure. ``loaded`` says which form of each
module runs. Needs mypy (which brings mypyc) and a C compiler only to build.
"""

from __future__ import annotations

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
"""Set to a build directory (or 1 for ``DEFAULT_DIR``) to select the compiled modules; 0 or
empty selects the pure ones."""

GROUP = "auv_compiled"
"""The name of the build's shared library (mypyc's group)."""

MODULES = (
    "auvlink.geo",
    "autopilot.core.observer",
    "autopilot.core.ladrc",
    "autopilot.core.allocation",
    "autopilot.core.trajectory",
    "sitl.dynamics",
    "sitl.sensors",
    "sitl.closed_loop",
    "autopilot.core.thruster_monitor",
    "sitl.events",
    "autopilot.core.guidance.profile",
    "autopilot.core.guidance.paths",
    "autopilot.core.guidance.executor",
    "campaign.metrics",
)
"""What is compiled: the in-process loop's hot path, the loop itself included, the legs of a
mission (guidance's executor, paths and profiles: most of its time in the spiral mission) and a
campaign run's figures. Not the records (auvlink/records.py): orjson, which encodes them for
the bus, crashes on a compiled dataclass."""


def source_of(module: str) -> Path:
    return ROOT / (module.replace(".", "/") + ".py")


def build(target: Path = DEFAULT_DIR, modules: tuple[str, ...] = MODULES) -> None:
    """Compile ``modules`` into ``target`` (a subprocess: mypyc's setup runs in a clean one)."""
    target.mkdir(parents=True, exist_ok=True)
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


def loadable(target: Path = DEFAULT_DIR) -> bool:
    """Whether ``target`` holds a build this interpreter can load."""
    return (target / f"{GROUP}__mypyc{importlib.machinery.EXTENSION_SUFFIXES[0]}").is_file()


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


def activate(target: Path | None = None) -> None:
    """Prefer the compiled modules in ``target`` (default: ``$AUV_COMPILED``, else nothing)
    for every module not yet imported. Call before the first import of ``MODULES``."""
    if target is None:
        chosen = os.environ.get(ENV_VAR, "")
        if chosen in ("", "0"):
            return
        target = DEFAULT_DIR if chosen == "1" else Path(chosen)
    target = target.resolve()
    if not any(isinstance(f, _BuildFinder) and f.target == target for f in sys.meta_path):
        sys.meta_path.insert(0, _BuildFinder(target))


def choice_for_workers() -> str:
    """What ``ENV_VAR`` a campaign's local workers get: this process's, else ``DEFAULT_DIR``
    when this interpreter can load the build there, else 0 (the pure modules)."""
    chosen = os.environ.get(ENV_VAR, "")
    if chosen:
        return chosen
    return str(DEFAULT_DIR) if loadable(DEFAULT_DIR) else "0"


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
