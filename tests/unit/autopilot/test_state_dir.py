"""The state directory: what survives a restart, written atomically off the control loop,
and what it says when a file cannot be read or written."""

import json
import math
from dataclasses import asdict

import pytest

from autopilot.mavlink.onboard import Onboard
from autopilot.state_dir import StateDir, StateDirError, StateFileError
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.vehicle import load_vehicle


def vehicle_with(state: StateDir) -> Onboard:
    return Onboard.build(
        load_vehicle("auv"),
        on_mission_stored=state.save_mission,
        on_params_stored=state.save_params,
    )


def test_parameters_and_mission_persist_across_a_restart(tmp_path):
    state = StateDir(tmp_path)
    first = vehicle_with(state)
    first.params.set("ADRC_PSI_W0", 25.0)
    first.params.set("FS_GCS_ENABLE", 3)
    first.missions.replace(paper_spiral_mission(depth=20.0))
    state.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mission.json", "params.json"]
    saved = json.loads((tmp_path / "params.json").read_text())
    assert saved["params"] == {"ADRC_PSI_W0": 25.0, "FS_GCS_ENABLE": 3}

    again_state = StateDir(tmp_path)
    stored, warnings = again_state.load_params()
    again = vehicle_with(again_state)
    assert again.params.load(stored) == [] and warnings == []
    assert again.params.get("ADRC_PSI_W0") == 25.0
    assert again.controller.axes["psi"].gains.w0 == 25.0
    assert repr(again_state.load_mission()) == repr(paper_spiral_mission(depth=20.0))  # NaN yaw
    again_state.close()


def test_a_value_that_cannot_be_written_takes_effect_and_the_problem_is_said(tmp_path):
    state = StateDir(tmp_path)
    (tmp_path / "params.json").mkdir()  # the file's place is taken by a folder
    onboard = vehicle_with(state)
    onboard.params.set("ADRC_PSI_W0", 25.0)
    state.close()
    assert onboard.params.get("ADRC_PSI_W0") == 25.0
    [problem] = state.problems()
    assert problem.startswith("Parameters not saved, lost on restart: cannot write")


def test_a_folder_that_cannot_hold_the_state_is_refused_at_start(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(StateDirError, match="state directory"):
        StateDir(blocker / "state")


@pytest.mark.parametrize("content", ['{"version": 1, "params": {"ADRC_X', "[1, 2]", "\x00\xff"])
def test_a_corrupt_parameter_file_gives_defaults_and_a_warning(tmp_path, content):
    (tmp_path / "params.json").write_bytes(content.encode("latin-1"))
    state = StateDir(tmp_path)
    stored, warnings = state.load_params()
    state.close()
    assert stored == {}
    assert len(warnings) == 1 and "corrupt" in warnings[0] and "using defaults" in warnings[0]


def test_a_corrupt_mission_file_is_an_error_that_names_it(tmp_path):
    (tmp_path / "mission.json").write_text('{"version": 1, "items": [{"seq": 0}]}')
    state = StateDir(tmp_path)
    with pytest.raises(StateFileError, match="items are malformed"):
        state.load_mission()
    state.close()


def test_a_mission_kept_under_the_other_identity_is_not_misread(tmp_path):
    """Under ArduPilot's convention row 0 is home; a mission kept by a generic vehicle would
    have its first real item taken for home."""
    generic = StateDir(tmp_path, home_item=False)
    generic.save_mission(tuple(paper_spiral_mission(depth=20.0)))
    generic.close()
    ardupilot = StateDir(tmp_path, home_item=True)
    with pytest.raises(StateFileError, match="under the other identity"):
        ardupilot.load_mission()
    ardupilot.close()
    again = StateDir(tmp_path, home_item=False)
    assert len(again.load_mission()) == 4
    again.close()


def _strict(text: str):
    """JSON as a strict reader takes it: NaN and Infinity are no JSON."""

    def refuse(constant: str):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_the_mission_file_is_strict_json_with_null_for_nan_and_reads_back(tmp_path):
    spiral = paper_spiral_mission(depth=20.0)
    assert any(math.isnan(item.param4) for item in spiral)
    state = StateDir(tmp_path)
    state.save_mission(tuple(spiral))
    state.close()
    doc = _strict((tmp_path / "mission.json").read_text())
    assert [i["param4"] for i in doc["items"]] == [
        None if math.isnan(item.param4) else item.param4 for item in spiral
    ]
    again = StateDir(tmp_path)
    assert repr(again.load_mission()) == repr(spiral)
    again.close()


def test_a_mission_file_written_with_nan_still_loads(tmp_path):
    spiral = paper_spiral_mission(depth=20.0)
    old = {"version": 1, "home_item": False, "items": [asdict(i) for i in spiral]}
    (tmp_path / "mission.json").write_text(json.dumps(old))
    assert "NaN" in (tmp_path / "mission.json").read_text()
    state = StateDir(tmp_path)
    assert repr(state.load_mission()) == repr(spiral)
    state.close()
