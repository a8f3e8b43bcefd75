"""The scalar core compiled by mypyc, beside the pure modules: same source, native code.

``build`` compiles ``MODULES`` from the repository's own files into a directory of its own
(``build/compiled`` by default), never next to the sources, so the pure modules stay what an
install without a compiler imports. ``activate`` puts that directory in front of each
package's search path before the modules are first imported; a module with no compiled form
there (or a build for another Python) is imported pure. ``loaded`` says which form of each
module runs. Needs mypy (which brings mypyc) and a C compiler only to build.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_DIR = ROOT / "build" / "compiled"
ENV_VAR = "AUV_COMPILED"
"""Set to a build directory (or 1 for ``DEFAULT_DIR``) to select the compiled modules."""

GROUP = "auv_compiled"
"""The name of the build's shared library (mypyc's group)."""

MODULES = (
    "auvlink.geo",
    "autopilot.core.observer",
    "autopilot.core.ladrc",
    "autopilot.core.allocation",
    "autopilot.core.trajectory",
    "autopilot.core.controller",
    "sitl.dynamics",
    "sitl.sensors",
    "sitl.closed_loop",
    "autopilot.core.thruster_monitor",
    "sitl.events",
)
"""What is compiled: the in-process loop's hot path, the loop itself included. Not the records
(auvlink/records.py): orjson, which encodes them for the bus, crashes on a compiled dataclass."""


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


def activate(target: Path | None = None) -> None:
    """Prefer the compiled modules in ``target`` (default: ``$AUV_COMPILED``, else nothing)
    for every module not yet imported. Call before the first import of ``MODULES``."""
    if target is None:
        chosen = os.environ.get(ENV_VAR, "")
        if not chosen:
            return
        target = DEFAULT_DIR if chosen == "1" else Path(chosen)
    target = target.resolve()
    if str(target) not in sys.path:
        sys.path.append(str(target))  # the group's shared library, imported by name
    for package in sorted({m.rpartition(".")[0] for m in MODULES}):
        pkg = importlib.import_module(package)
        folder = str(target / package.replace(".", "/"))
        if folder not in pkg.__path__:
            pkg.__path__.insert(0, folder)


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
