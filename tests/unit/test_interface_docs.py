"""docs/interfaces.md's command, telemetry and mode tables are what the registries say today."""

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.modes import MODES
from autopilot.mavlink import telemetry
from autopilot.mavlink.commands import HANDLERS
from auvlink.mavlink.modes import Mode
from tools.interface_docs import DOC, END, SECTIONS, begin, summary, update


def test_the_tables_are_generated_from_the_registries():
    text = DOC.read_text(encoding="utf-8")
    assert update(text) == text, "docs/interfaces.md is stale: run python -m tools.interface_docs"


def _section(name: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    return text.partition(begin(name))[2].partition(END)[0]


def test_every_command_message_and_mode_has_its_row():
    commands, streams, modes = (_section(name) for name in ("commands", "telemetry", "modes"))
    for number in HANDLERS:
        name = mavlink.enums["MAV_CMD"][number].name.removeprefix("MAV_CMD_")
        assert f"| {name} | {number} | " in commands
    for name, module in telemetry.MODULES.items():
        rate = "on request only" if module.STREAM is None else f"{module.STREAM.rate:g}"
        assert f"| {name} | {rate} | " in streams
    for mode in Mode:
        assert f"| {mode.name} | {mode.value} | " in modes


def test_every_mode_the_vehicle_names_has_its_class():
    assert set(MODES) == set(Mode)
    assert all(cls.number is mode for mode, cls in MODES.items())


def test_a_table_says_what_the_code_says():
    """A handler's docstring, changed, changes its row (the text is the code's, not a copy)."""
    handler = HANDLERS[mavlink.MAV_CMD_GET_HOME_POSITION]
    assert f"| {summary(handler)} |" in SECTIONS["commands"]()


@pytest.mark.parametrize(
    ("broken", "why"),
    [
        (lambda t: t.replace(begin("modes"), ""), "exactly one"),
        (lambda t: t.replace(begin("modes"), begin("modes") * 2), "exactly one"),
        (lambda t: t.rpartition(END)[0] + t.rpartition(END)[2], "no '<!-- end generated -->'"),
        (lambda t: t.replace(END, "", 1), "before the next"),
    ],
    ids=["missing", "twice", "no end", "end missing before the next"],
)
def test_markers_out_of_place_are_a_clear_error(broken, why):
    with pytest.raises(ValueError, match=why):
        update(broken(DOC.read_text(encoding="utf-8")))


def test_a_declaration_without_a_docstring_is_refused():
    def undocumented():
        pass

    with pytest.raises(ValueError, match="has no docstring"):
        summary(undocumented)
