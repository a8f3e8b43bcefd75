"""The optional parts of the install: what each extra brings, and the one-line error of a
command whose extra is missing (a library made unimportable: None in sys.modules)."""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import pytest

from auvlink.extras import EXTRA_OF, MissingExtraError, require
from campaign import cli

PYPROJECT = Path(__file__).parents[3] / "pyproject.toml"
DISTRIBUTION_OF = {"tomli_w": "tomli-w"}
"""Module -> its distribution's name, where they differ."""


def _names(requirements: list[str]) -> set[str]:
    return {r.split(";")[0].split("[")[0].split("=")[0].split(">")[0].split("<")[0].strip()
            for r in requirements}  # fmt: skip


def test_the_base_install_is_the_vehicle_and_the_extras_bring_what_the_errors_name():
    project = tomllib.loads(PYPROJECT.read_text())["project"]
    base = _names(project["dependencies"])
    extras = {k: _names(v) for k, v in project["optional-dependencies"].items()}
    for module, extra in EXTRA_OF.items():
        name = DISTRIBUTION_OF.get(module, module)
        assert name in extras[extra], (module, extra)
        assert name not in base, module
    assert {"dask", "distributed", "scipy", "matplotlib", "pyarrow", "py-spy"}.isdisjoint(base)
    assert "auv-ladrc-sitl" in extras["dev"]  # dev = test + plots + campaign, and ruff
    dev = next(r for r in project["optional-dependencies"]["dev"] if "auv-ladrc-sitl" in r)
    assert set(dev.split("[")[1].rstrip("]").split(",")) == {"test", "plots", "campaign"}
    assert {"pytest", "pytest-timeout", "hypothesis", "mavsdk", "psutil", "pyserial",
            "pynmeagps", "defusedxml"} <= extras["test"]  # fmt: skip
    assert all("py-spy" not in names for names in extras.values())


def test_a_missing_library_is_one_line_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingExtraError) as raised:
        require("groundstation log plot", "matplotlib")
    assert str(raised.value) == (
        "groundstation log plot needs matplotlib, which is not installed "
        "(pip install 'auv-ladrc-sitl[plots]')"
    )
    require("campaign run", "dask", "scipy")  # installed: nothing said


def test_campaign_commands_without_their_extras_say_so_and_write_nothing(
    monkeypatch, capsys, tmp_path
):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "scipy", None)
    assert cli.main(["report", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        "campaign: error: campaign report needs matplotlib, scipy, which are not installed "
        "(pip install 'auv-ladrc-sitl[campaign,plots]')\n"
    )
    monkeypatch.setitem(sys.modules, "dask", None)
    out = tmp_path / "out"
    assert cli.main(["run", "paper-robustness-mc", "--limit", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("campaign: error: campaign run needs dask, scipy, which are not")
    assert err.endswith("(pip install 'auv-ladrc-sitl[campaign]')\n") and err.count("\n") == 1
    assert not out.exists()
