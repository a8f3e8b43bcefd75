"""Which form of the core a campaign process flies: chosen before the core is imported, said
in the worker check and in every result, and the same numbers whatever the form (each case in
a fresh interpreter: a module's form is chosen once per process)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from campaign.runs import reference_digest
from kernels import compiled

CHECK = """
import json
from campaign.runs import reference_case, fly_case, worker_check
print(json.dumps({"check": worker_check(), "form": fly_case(reference_case())["form"]}))
"""


def _check(choice: str, cwd) -> dict:
    """A campaign process as a Dask worker is one: run from elsewhere than the repository, the
    project found through its install, ``AUV_COMPILED`` set to ``choice``."""
    env = {"PATH": "/usr/bin:/bin", compiled.ENV_VAR: choice}
    done = subprocess.run(
        [sys.executable, "-c", CHECK], cwd=cwd, env=env, capture_output=True, text=True,
        timeout=50,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_build_for_another_python_leaves_the_worker_pure_and_it_says_so(tmp_path):
    build = tmp_path / "other-python"
    for package in {m.rpartition(".")[0] for m in compiled.MODULES}:  # folders, no module
        (build / package.replace(".", "/")).mkdir(parents=True, exist_ok=True)
    (build / f"{compiled.GROUP}__mypyc.cpython-39-x86_64-linux-gnu.so").write_bytes(b"")
    got = _check(str(build), tmp_path)
    assert got["check"]["form"] == got["form"] == "pure"
    assert got["check"]["digest"] == reference_digest()


def test_auv_compiled_0_chooses_the_pure_modules(tmp_path):
    got = _check("0", tmp_path)
    assert got["check"]["form"] == "pure"
    assert got["check"]["digest"] == reference_digest()


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_a_compiled_worker_flies_the_pure_reference_digest_and_says_compiled(tmp_path):
    if not compiled.loadable(compiled.DEFAULT_DIR):
        pytest.skip("no compiled build (make compiled)")
    assert compiled.choice_for_workers() in (str(compiled.DEFAULT_DIR), "1")
    got = _check(str(compiled.DEFAULT_DIR), tmp_path)
    assert got["check"]["form"] == got["form"] == "compiled"
    assert got["check"]["digest"] == _check("0", tmp_path)["check"]["digest"]
