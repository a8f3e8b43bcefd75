"""Line numbers of TOML keys: the one finder that scenario, vehicle and campaign spec errors use."""

from __future__ import annotations

import tomllib

from auvlink.toml_lines import TomlLines

TEXT = """\
name = "x"                       # 1
seed = 3
"quoted key" = 1

[battery]                        # 5
capacity = 10.0
cells.count = 4

[[event]]                        # 9
at = 0.0
type = "current"
speed = { uniform = [0.0, 0.3] }

[[event]]                        # 14
at = 1.0
scale = { m11 = { normal = [1.0, 0.1] } }

[event.period]                   # 18
every = 2.0

[[thrusters]]                    # 21
motor = "a"
"""


def test_every_key_is_found_under_its_full_path():
    tomllib.loads(TEXT)  # the text is valid TOML
    lines = TomlLines(TEXT)
    assert lines.find(("name",)) == 1
    assert lines.find(("quoted key",)) == 3
    assert lines.find(("battery", "capacity")) == 6
    assert lines.find(("battery", "cells", "count")) == 7  # a dotted key
    assert lines.find(("battery", "cells")) == 7
    assert lines.find(("event", 1, "speed")) == 12
    assert lines.find(("event", 2, "at")) == 15
    assert lines.find(("event", 2, "period")) == 18  # a sub-table of the last [[event]]
    assert lines.find(("event", 2, "period", "every")) == 19
    assert lines.find(("event", 1, "period")) == 9  # not in event 1: its header


def test_a_missing_key_has_its_nearest_enclosing_line():
    lines = TomlLines(TEXT)
    assert lines.find(("event", 2, "scale", "m11", "normal")) == 16  # inside an inline table
    assert lines.find(("battery", "voltage")) == 5
    assert lines.find(("event", 3, "at")) is None  # no third [[event]]
    assert lines.find(("nowhere",)) is None


def test_the_named_lookups():
    lines = TomlLines(TEXT)
    assert lines.top_level("seed") == 2
    assert lines.top_level("battery") == 5
    assert lines.top_level("event") == 9
    assert lines.top_level("capacity") is None  # only inside [battery]
    assert lines.in_table("battery", "capacity") == 6
    assert lines.in_table("battery", "") == 5
    assert lines.in_table("limits", "depth") is None
    assert lines.in_array("event", 2, "scale") == 16
    assert lines.in_array("event", 2, "") == 14
    assert lines.in_array("event", 5, "at") is None
    assert lines.locate("thrusters[0].motor") == 22
    assert lines.locate("thrusters[0]") == 21
    assert lines.locate("thrusters[4].motor") is None
    assert lines.locate("battery.capacity") == 6
    assert lines.locate("seed") == 2
    assert lines.locate("limits.depth") is None
