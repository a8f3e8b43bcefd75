"""`campaign check` and `campaign list` as they print: every input with its distribution whole,
counts in the singular where there is one."""

from __future__ import annotations

from campaign import cli

SPEC = """\
name = "one"
draws = 1
controllers = ["ladrc"]
duration = 10.0

[[event]]
at = 2.0
type = "parameters"
scale = { m11 = { normal = [1.0, 0.1], min = 0.8, max = 1.2 }, d11 = { normal = [1.0, 0.1] } }
"""


def test_check_shows_a_truncated_normal_with_its_bounds(tmp_path, capsys):
    spec = tmp_path / "one.toml"
    spec.write_text(SPEC)
    assert cli.main(["check", str(spec)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "  input event1.parameters.scale.m11: normal [1, 0.1] truncated to [0.8, 1.2]" in out
    assert "  input event1.parameters.scale.d11: normal [1, 0.1]" in out  # not truncated
    assert "  1 run: 1 draw (random, seed 0) x 1 gain point x ladrc" in out
