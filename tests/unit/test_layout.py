"""The layout's import rules, read from the source as the interpreter would run it.

- The core (``autopilot/core``) and the vehicle's protocol services (``autopilot/mavlink``) do
  no I/O: neither they nor any project module they pull in imports a socket, clock, file,
  thread or process module. Imports under ``if TYPE_CHECKING:`` do not run and do not count.
- ``auvlink`` is the shared layer: it imports none of the packages built on it.
- ``groundstation`` is a client: it does not import the vehicle (``autopilot``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROJECT = ("autopilot", "auvlink", "sitl", "groundstation", "campaign", "tools")
IO_MODULES = {
    "socket", "select", "selectors", "time", "os", "io", "pathlib", "tempfile", "shutil",
    "subprocess", "threading", "multiprocessing", "signal", "asyncio", "datetime", "sys",
    "zenoh", "mcap", "fcntl",
}  # fmt: skip
PURE = ("autopilot/core", "autopilot/mavlink")


def module_file(name: str) -> Path | None:
    """The project file of a dotted module name (a package's __init__), None if not ours."""
    if name.split(".")[0] not in PROJECT:
        return None
    base = ROOT.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def runtime_imports(path: Path) -> set[str]:
    """Every module the file imports when it runs (relative imports resolved)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for n in ast.walk(node))
    package = module_name(path).rsplit(".", 1)[0] if path.name != "__init__.py" else None
    names: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = (package or module_name(path)).split(".")
                base = ".".join(anchor[: len(anchor) - node.level + 1] + ([base] if base else []))
            names.add(base)
            names.update(
                f"{base}.{alias.name}"
                for alias in node.names
                if module_file(f"{base}.{alias.name}")
            )
    return names


def project_closure(start: Path) -> dict[Path, set[str]]:
    """Every project file ``start`` pulls in at run time, with its imports."""
    seen: dict[Path, set[str]] = {}
    todo = [start]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen[path] = runtime_imports(path)
        for name in seen[path]:
            parts = name.split(".")
            for i in range(1, len(parts) + 1):  # importing a.b.c runs a and a.b too
                f = module_file(".".join(parts[:i]))
                if f is not None and f not in seen:
                    todo.append(f)
    return seen


def files_of(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


@pytest.mark.parametrize("path", [p for d in PURE for p in files_of(d)], ids=str)
def test_the_core_and_the_protocol_services_do_no_io(path):
    offending = {
        f"{f.relative_to(ROOT)} imports {name}"
        for f, names in project_closure(path).items()
        for name in names
        if name.split(".")[0] in IO_MODULES
    }
    assert not offending, sorted(offending)


def test_the_core_does_not_reach_into_the_shell_or_the_services():
    for path in files_of("autopilot/core"):
        for name in runtime_imports(path):
            if name.startswith("autopilot"):
                assert name.startswith("autopilot.core"), f"{path.name} imports {name}"


@pytest.mark.parametrize(
    ("folder", "forbidden"),
    [
        ("auvlink", ("autopilot", "sitl", "groundstation", "campaign", "tools")),
        ("groundstation", ("autopilot", "tools")),
    ],
)
def test_layers_import_only_downwards(folder, forbidden):
    offending = [
        f"{path.relative_to(ROOT)} imports {name}"
        for path in files_of(folder)
        for name in runtime_imports(path) | _type_only_imports(path)
        if name.split(".")[0] in forbidden
    ]
    assert not offending, offending


def _type_only_imports(path: Path) -> set[str]:
    """Imports under TYPE_CHECKING: a layer must not know the types above it either."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for inner in ast.walk(node):
                if isinstance(inner, ast.ImportFrom) and inner.module:
                    names.add(inner.module)
                elif isinstance(inner, ast.Import):
                    names.update(a.name for a in inner.names)
    return names


def test_the_rules_see_a_violation():
    """The checker itself: a file that imports time is caught, through a project import too."""
    closure = project_closure(ROOT / "autopilot" / "process.py")
    assert "time" in closure[ROOT / "autopilot" / "scheduler.py"]
    assert "socket" in closure[ROOT / "auvlink" / "mavlink" / "endpoint.py"]
