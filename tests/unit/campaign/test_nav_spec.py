"""The navigation campaign (campaign/specs/nav-sensors-mc.toml): the bundled spec parses, its
sensor noise and faults are drawn into each draw's vehicle and scenario, two draws fly in
process on the estimator (short), and every bad value of the schema's navigation parts is
refused naming its line and field."""

from __future__ import annotations

import tomllib
from importlib import resources

import pytest

from auvlink.vehicle import parse_vehicle
from campaign.execute import plan
from campaign.metrics import METRIC_NAMES
from campaign.runs import fly_case
from campaign.spec import load_spec, parse_spec
from campaign.spec_errors import SpecError

pytestmark = pytest.mark.timeout(120)

BUNDLED = (resources.files("campaign") / "specs" / "nav-sensors-mc.toml").read_text()
SHORT = 40.0
"""Simulated seconds per run here: the dive's first 10 m."""


def test_the_bundled_spec_draws_the_sensors_and_the_faults():
    spec = load_spec("nav-sensors-mc")
    assert spec.nav == "sensors" and spec.mission == "survey"
    names = {i.name for i in spec.inputs}
    assert {"sensors.usbl.noise", "sensors.dvl.noise", "sensors.imu.gyro_noise"} <= names
    assert {"event1.dvl-lock-loss.present", "event2.usbl-outliers.probability"} <= names
    assert "event2.usbl-outliers.present" in names  # its presence, given as presence = 0.5
    assert spec.runs == 400


@pytest.fixture(scope="module")
def two_draws():
    text = BUNDLED.replace("draws = 200", "draws = 2").replace(
        "duration = 400.0", f"duration = {SHORT}"
    )
    spec = parse_spec(text, "nav-sensors-mc.toml")
    draws, cases = plan(spec)
    return spec, draws, cases


def test_each_draws_vehicle_carries_its_drawn_sensor_noise(two_draws):
    _, draws, cases = two_draws
    noise = []
    for draw in draws:
        case = next(c for c in cases if c.draw == draw.index)
        vehicle = parse_vehicle(case.vehicle, "draw")
        assert vehicle.sensors.usbl.noise == pytest.approx(draw.inputs["sensors.usbl.noise"])
        assert vehicle.sensors.dvl.noise == pytest.approx(draw.inputs["sensors.dvl.noise"])
        assert vehicle.sensors.seafloor_depth == 60.0
        assert 0.3 <= vehicle.sensors.usbl.noise <= 1.0
        noise.append(vehicle.sensors.usbl.noise)
        events = tomllib.loads(case.scenario)["event"]
        absent = sum(1 for k, v in draw.inputs.items() if k.endswith(".present") and v == 0.0)
        assert len(events) == 6 - absent  # each fault in force in its share of the draws
    assert noise[0] != noise[1]


def test_two_draws_fly_on_the_estimator_paired(two_draws):
    _, draws, cases = two_draws
    assert len(cases) == 4 and {c.nav for c in cases} == {"sensors"}
    results = [fly_case(c) for c in cases]
    for result in results:
        assert result["status"] == "ok", result
        m = result["metrics"]
        assert set(m) == set(METRIC_NAMES)
        for axis in ("x", "y"):
            assert 0.0 < m[f"nav_rms_{axis}"] < 3.0  # a real estimate; GPS then USBL bound it
        assert m["nav_rms_z"] < 0.1
    by_draw = {}
    for case, result in zip(cases, results, strict=True):
        by_draw.setdefault(case.draw, []).append(result["metrics"]["nav_rms_x"])
    for d in draws:
        ladrc, pid = by_draw[d.index]
        assert ladrc != pid  # the controllers fly differently on the same sensors' noise...
    assert by_draw[draws[0].index][0] != by_draw[draws[1].index][0]  # ...and draws differ


MINIMAL = """\
draws = 2
mission = "survey"
nav = "sensors"
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('nav = "perfect"\n', "nav: must be one of ideal, sensors, got 'perfect'"),
        (
            "[sensors.usbl]\nnoise = 0.4\n",
            'sensors: draws the sensors: it needs nav = "sensors"',
        ),
        (
            MINIMAL + "[sensors.usbl]\nnoise = { uniform = [0.5, 150.0] }\n",
            "reaches 150",
        ),
        (MINIMAL + "[sensors.sonar]\nnoise = 1.0\n", "sensors.sonar: is not a sensor or field"),
        (MINIMAL + "[sensors.dvl]\nnoice = 1.0\n", "is not a field of dvl"),
        (MINIMAL + '[sensors.dvl]\nnoise = "low"\n', "must be a number or a distribution"),
        (
            MINIMAL + '[[event]]\nat = 1.0\ntype = "nav-noise"\nx = 0.1\n',
            "nav-noise acts on the ideal fix only",
        ),
        (
            MINIMAL + '[[event]]\nat = 1.0\ntype = "gps-loss"\npresence = 0.5\n',
            "is for usbl-outliers: use probability",
        ),
        (
            MINIMAL + '[[event]]\nat = 1.0\ntype = "usbl-outliers"\nprobability = 0.2\n'
            "presence = 1.5\n",
            "must be in (0, 1] (usbl-outliers's presence in a draw), got 1.5",
        ),
    ],
)
def test_bad_navigation_values_are_refused_with_their_field(text, message):
    with pytest.raises(SpecError) as err:
        parse_spec(text, "bad.toml")
    assert message in str(err.value)
    assert str(err.value).startswith("bad.toml:")
