"""The layout's import rules (docs/architecture.md, "Packages and their rules").

The rules are import-linter contracts in pyproject.toml (``[tool.importlinter]``): which
package may import which, the core and the protocol services doing no I/O through any module
they pull in, no import cycle between the modules of one package. This layer runs
``lint-imports`` on the tree, and on a copy of it with a rule broken, so a contract that
stopped seeing anything would fail here too. The one rule import-linter cannot express is
checked here by reading the source: the contracts count imports under ``TYPE_CHECKING`` (a
layer must not know the types above it, a cycle of type-only imports is still a cycle), so the
I/O contract lets the core and the services name the vehicle file's types, and this module
checks that such an import never runs.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LINT_IMPORTS = Path(sys.executable).parent / "lint-imports"
PACKAGES = ("autopilot", "auvlink", "sitl", "groundstation", "campaign", "tools")
PURE = ("autopilot/core", "autopilot/mavlink")
TYPE_ONLY = "auvlink.vehicle"
"""Loading a vehicle file is I/O; the pure parts may import it for its types alone."""
LINT_TIMEOUT_S = 45


def lint_imports(root: Path) -> subprocess.CompletedProcess[str]:
    assert LINT_IMPORTS.is_file(), f"{LINT_IMPORTS} is missing: make setup installs it"
    return subprocess.run(
        [str(LINT_IMPORTS), "--no-cache"],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=LINT_TIMEOUT_S,
    )


def test_every_import_rule_is_kept():
    result = lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def _copy_of_the_tree(tmp_path: Path) -> Path:
    for package in PACKAGES:
        shutil.copytree(
            ROOT / package, tmp_path / package, ignore=shutil.ignore_patterns("__pycache__")
        )
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    return tmp_path


@pytest.mark.parametrize(
    ("module", "line", "contract"),
    [
        ("autopilot/core/ladrc.py", "import time", "the core and the protocol services do no I/O"),
        ("autopilot/mavlink/streams.py", "import autopilot.state_dir", "in the vehicle, the shell"),
        ("autopilot/process.py", "import sitl.dynamics", "the vehicle imports auvlink only"),
        ("auvlink/geo.py", "import campaign.metrics", "auvlink is the shared layer"),
        ("groundstation/link/core.py", "import autopilot.core.ladrc", "groundstation is a client"),
        ("sitl/dynamics.py", "import autopilot.mavlink.streams", "the simulator imports"),
        ("campaign/metrics.py", "import groundstation.link", "campaigns import"),
        ("auvlink/files.py", "import auvlink.vehicle", "no import cycle"),
        ("autopilot/core/ladrc.py", "import auvlink.geo", None),
    ],
)
def test_the_rules_see_a_violation(tmp_path, module, line, contract):
    """A copy of the tree with one import added breaks the contract named (auvlink.vehicle
    imports auvlink.files, so the cycle); an import the rules allow breaks none."""
    tree = _copy_of_the_tree(tmp_path)
    path = tree / module
    path.write_text(path.read_text(encoding="utf-8") + f"\n{line}\n", encoding="utf-8")
    result = lint_imports(tree)
    if contract is None:
        assert result.returncode == 0, result.stdout + result.stderr
        return
    assert result.returncode == 1, result.stdout + result.stderr
    _, _, broken = result.stdout.partition("Broken contracts")
    assert f"\n{contract}" in broken, result.stdout


def _runs(tree: ast.Module) -> list[ast.stmt]:
    """The import statements that run: not those under ``if TYPE_CHECKING:``."""
    skipped = {
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for inner in ast.walk(node)
    }
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Import | ast.ImportFrom) and id(node) not in skipped
    ]


def _imported(node: ast.stmt) -> list[str]:
    """Every module the statement may import (``from a import b`` may import ``a.b``)."""
    if isinstance(node, ast.ImportFrom):
        base = node.module or ""
        return [base] + [f"{base}.{alias.name}" for alias in node.names]
    return [alias.name for alias in node.names]


@pytest.mark.parametrize(
    "path", [p for d in PURE for p in sorted((ROOT / d).rglob("*.py"))], ids=str
)
def test_the_pure_parts_import_the_vehicle_file_for_its_types_only(path):
    running = [
        f"line {node.lineno}: {name}"
        for node in _runs(ast.parse(path.read_text(encoding="utf-8")))
        for name in _imported(node)
        if name == TYPE_ONLY or name.startswith(TYPE_ONLY + ".")
    ]
    assert not running, running


def test_imports_under_type_checking_are_told_from_those_that_run():
    source = (
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    import time\n"
        "from auvlink import vehicle\n"
    )
    names = [name for node in _runs(ast.parse(source)) for name in _imported(node)]
    assert names == ["typing", "typing.TYPE_CHECKING", "auvlink", "auvlink.vehicle"]
