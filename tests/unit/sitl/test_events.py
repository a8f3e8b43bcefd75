"""The event player: lasting events end by themselves, faults reach the model, sensor and link."""

import math
import random

import numpy as np
import pytest

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import HoldPose
from auvlink.nav_readings import ImuFrame
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleModel, VehicleState
from sitl.events import (
    CurrentGust,
    CurrentSinusoid,
    Displacement,
    EventPlayer,
    LinkFault,
    NavBias,
    NavDropout,
    OceanCurrent,
    ThrusterFault,
    paper_robustness,
)
from sitl.link_impairment import LinkSettings
from sitl.nav_sensors.readings import DvlPing, GpsReading, PressureReading, UsblReading
from sitl.nav_sensors.schedule import NavSensors
from sitl.scenario import load_scenario, parse_scenario
from sitl.sensors import NavSensor

AUV = load_vehicle("auv")
POSE = (2.0, -1.0, 10.0, 0.5)
REST = VehicleState(0.0, *POSE, 0.0, 0.0, 0.0, 0.0)


def _player(events, vehicle=AUV, time_base="simulation"):
    model = VehicleModel(vehicle, REST)
    return EventPlayer(events, model, NavSensor(0), random.Random(0), time_base), model


def test_a_gust_adds_to_the_current_and_ends_by_itself():
    p, model = _player([OceanCurrent(0.0, north=0.1), CurrentGust(1.0, 2.0, east=0.5)])
    p.update(0.5)
    assert model.current == (0.1, 0.0, 0.0)
    p.update(1.0)
    assert model.current == (0.1, 0.5, 0.0)
    p.update(2.99)
    assert model.current == (0.1, 0.5, 0.0)
    p.update(3.0)
    assert model.current == (0.1, 0.0, 0.0)
    assert p.finished


def test_a_new_base_current_keeps_the_gust_on_top():
    p, model = _player([CurrentGust(0.0, 10.0, down=0.2), OceanCurrent(1.0, east=-0.3)])
    p.update(1.0)
    assert model.current == (0.0, -0.3, 0.2)


def test_a_sinusoidal_current_varies_between_events():
    p, model = _player([CurrentSinusoid(10.0, (0.2, 0.0, 0.1), (100.0, math.inf, 40.0))])
    p.update(35.0)  # a quarter period of north, 5/8 of down
    assert model.current[0] == pytest.approx(0.2)
    assert model.current[2] == pytest.approx(0.1 * math.sin(2 * math.pi * 25 / 40))
    p.update(60.0)
    assert model.current[0] == pytest.approx(0.0, abs=1e-12)


def _force_after_a_step(model: VehicleModel, thrust: float = 50.0):
    model.command_thrust([thrust] * len(model.params.thrusters))
    model.step()
    return np.array(model.thruster_force())


def test_a_failed_thruster_takes_its_column_out_of_the_force():
    plant = AUV.unlimited()  # no lag: the force follows the command within the step
    healthy = _force_after_a_step(VehicleModel(plant, REST))
    p, model = _player([ThrusterFault(0.0, "front-right")], plant)
    p.update(0.0)
    failed = _force_after_a_step(model)
    column = np.array(plant.thrusters[0].generalised_force())
    assert np.allclose(failed, healthy - 50.0 * column)
    assert not np.allclose(failed, healthy)


def test_thruster_faults_by_name_or_index_latest_wins_and_ends():
    p, model = _player(
        [
            ThrusterFault(0.0, "rear-left", 0.5),
            ThrusterFault(1.0, 3, 0.0, duration=2.0),
            ThrusterFault(1.5, "vertical-rear-left", 0.8, duration=1.0),
        ]
    )
    p.update(0.0)
    assert model.efficiency == [1.0, 1.0, 1.0, 0.5, 1.0, 1.0, 1.0, 1.0]
    p.update(1.6)
    assert model.efficiency == [1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.8]
    p.update(3.0)
    assert model.efficiency == [1.0, 1.0, 1.0, 0.5, 1.0, 1.0, 1.0, 1.0]


def test_a_thruster_the_vehicle_lacks_is_refused_up_front():
    with pytest.raises(ValueError, match="no thruster 'stern'"):
        _player([ThrusterFault(0.0, "stern")])
    with pytest.raises(ValueError, match="no thruster 8"):
        _player([ThrusterFault(0.0, 8)])


def test_a_dropout_withholds_fixes_for_its_duration():
    p, model = _player([NavDropout(1.0, 0.5)])
    seen = []
    for k in range(200):
        t = k * 0.01
        p.update(t)
        seen.append(p.measure(VehicleState(t, *POSE, 0.0, 0.0, 0.0, 0.0)) is not None)
    seen = np.array(seen)
    t = np.arange(200) * 0.01
    assert not seen[(t > 1.0 - 1e-9) & (t < 1.5 - 1e-9)].any()
    assert seen[(t < 1.0 - 1e-9) | (t > 1.5 - 1e-9)].all()


def test_a_bias_step_offsets_the_fix_and_wraps_the_heading():
    p, _ = _player([NavBias(0.0, x=0.5, psi=3.0, duration=1.0)])
    p.update(0.0)
    fix = p.measure(REST)
    assert fix.x == pytest.approx(POSE[0] + 0.5)
    assert fix.psi == pytest.approx(POSE[3] + 3.0 - 2 * math.pi)
    p.update(1.0)
    assert p.measure(REST).x == POSE[0]


def test_link_faults_set_each_direction_and_end():
    lossy, slow = LinkSettings(loss=0.2), LinkSettings(delay=0.1)
    p, _ = _player([LinkFault(0.0, lossy), LinkFault(1.0, slow, "from-autopilot", duration=1.0)])
    p.update(0.0)
    assert (p.link_to_autopilot.settings, p.link_from_autopilot.settings) == (lossy, lossy)
    p.update(1.0)
    assert (p.link_to_autopilot.settings, p.link_from_autopilot.settings) == (lossy, slow)
    p.update(2.0)
    assert p.link_from_autopilot.settings == lossy


def test_an_armed_clock_starts_at_the_first_arming():
    events = [Displacement(1.0, dz=5.0), CurrentGust(0.0, 1.0, north=1.0)]
    p, model = _player(events, time_base="armed")
    p.update(50.0, armed=False)
    assert (model.state.z, model.current) == (POSE[2], (0.0, 0.0, 0.0))
    p.update(60.0, armed=True)
    assert model.current == (1.0, 0.0, 0.0)
    p.update(60.5, armed=False)  # disarming does not stop the clock
    p.update(61.0, armed=True)
    assert model.state.z == POSE[2] + 5.0
    assert model.current == (0.0, 0.0, 0.0)


def test_paper_robustness_through_the_player_scales_the_plant():
    p, model = _player(paper_robustness())
    p.update(0.0)
    assert model.params.m11 == pytest.approx(1.2 * AUV.m11)
    assert model.params.m22 == AUV.m22


def _hold(scenario, duration, vehicle=AUV):
    return run_closed_loop(
        vehicle, make_controller(vehicle), HoldPose(POSE), duration, REST, scenario
    )


def test_the_closed_loop_holds_the_pose_within_5_cm_in_a_03_current():
    log = _hold(load_scenario("current-0.3", AUV), 60.0)
    assert np.max(np.abs(log.tracking_error()[:, :3])) < 0.05
    assert np.max(np.abs(log.disturbance[-1, :2])) > 1e-3  # the observers did see the current


def test_the_closed_loop_flies_on_the_last_fix_through_a_dropout():
    """A displacement during a dropout goes unanswered until the fixes come back."""
    scenario = parse_scenario(
        """
        time_base = "armed"
        [[event]]
        at = 1.0
        type = "nav-dropout"
        duration = 2.0
        [[event]]
        at = 1.5
        type = "displacement"
        dx = 1.0
        """
    )
    log = _hold(scenario, 10.0)
    e = log.tracking_error()[:, 0]
    blind = (log.t > 1.6) & (log.t < 3.0)
    assert np.all(e[blind] < -0.9)  # still about 1 m off: the controller did not know
    assert np.all(np.abs(log.estimate[blind, 0] - POSE[0]) < 0.01)
    assert abs(e[-1]) < 0.05  # and it came back once it knew


def test_the_closed_loop_holds_the_biased_fix_not_the_truth():
    log = _hold([NavBias(1.0, y=0.5)], 15.0)
    assert log.truth[-1, 1] == pytest.approx(POSE[1] - 0.5, abs=0.02)


def test_the_closed_loop_holds_the_pose_in_a_current_over_a_lossy_link():
    events = [*load_scenario("lossy-link", AUV).events, OceanCurrent(0.0, east=-0.3)]
    log = _hold(events, 30.0)
    assert np.max(np.abs(log.tracking_error()[:, :3])) < 0.05


def _sensor_run(events_text: str, seconds: float, depth: float = 40.0):
    """(time, reading) of the navigation sensors over ``seconds`` at rest at ``depth``, with the
    scenario's events played on simulation time."""
    scenario = parse_scenario('time_base = "simulation"\n' + events_text, vehicle=AUV)
    model = VehicleModel(AUV, VehicleState(0.0, 30.0, 40.0, depth, 0.2, 0.0, 0.0, 0.0, 0.0))
    player = EventPlayer(scenario.events, model, NavSensor(0), random.Random(0), "simulation")
    sensors = NavSensors(AUV.sensors, 0.01, seed=3, faults=player.nav_faults,
                         seafloor_depth=scenario.seafloor_depth)  # fmt: skip
    out = []
    for _ in range(round(seconds / 0.01)):
        player.update(model.t)
        out += [(model.t, r) for r in sensors.sample(model.state, model.specific_force())]
        model.advance(0.01)
    return out


def _times(out, kind, start=0.0, end=math.inf):
    return [t for t, r in out if isinstance(r, kind) and start - 1e-9 <= t < end - 1e-9]


def test_a_dvl_lock_loss_silences_the_dvl_for_its_duration():
    out = _sensor_run('[[event]]\nat = 2\ntype = "dvl-lock-loss"\nduration = 3\n', 7.0)
    assert len(_times(out, DvlPing, 0.0, 2.0)) == 10
    assert _times(out, DvlPing, 2.0, 5.0) == []
    assert len(_times(out, DvlPing, 5.0)) == 10


def test_a_scenarios_seafloor_replaces_the_vehicles():
    out = _sensor_run("seafloor_depth = 200.0\n", 2.0)
    assert _times(out, DvlPing) == [] and _times(out, ImuFrame)
    pings = [r for _, r in _sensor_run("seafloor_depth = 55.0\n", 1.0) if isinstance(r, DvlPing)]
    assert {round(p.altitude, 6) for p in pings} == {15.0}


def test_a_compass_bias_step_moves_the_field_by_its_mgauss():
    out = _sensor_run('[[event]]\nat = 5\ntype = "compass-bias"\nx = 40\nduration = 5\n', 15.0)
    mags = [(t, r.mag[0]) for t, r in out if isinstance(r, ImuFrame) and r.mag is not None]

    def mean(a, b):
        xs = [m for t, m in mags if a - 1e-9 <= t < b - 1e-9]
        return sum(xs) / len(xs)

    standard_error = 5 * AUV.sensors.compass.noise / 1000.0 / math.sqrt(250)
    assert mean(5, 10) - mean(0, 5) == pytest.approx(0.040, abs=2 * standard_error)
    assert mean(10, 15) - mean(0, 5) == pytest.approx(0.0, abs=2 * standard_error)


def test_a_gps_loss_takes_the_surface_fix_away_for_its_duration():
    out = _sensor_run('[[event]]\nat = 1\ntype = "gps-loss"\nduration = 2\n', 4.0, depth=0.0)
    assert len(_times(out, GpsReading, 0.0, 1.0)) == 5
    assert _times(out, GpsReading, 1.0, 3.0) == []
    assert len(_times(out, GpsReading, 3.0)) == 5


def test_usbl_outliers_and_a_dropout_act_on_the_acoustic_fixes():
    text = (
        '[[event]]\nat = 5\ntype = "usbl-outliers"\nprobability = 1.0\nsize = 60\nduration = 5\n'
        '[[event]]\nat = 10\ntype = "usbl-dropout"\nduration = 5\n'
    )
    out = _sensor_run(text, 20.0)
    fixes = [r.reading for _, r in out if isinstance(r, UsblReading)]
    by_second = {round(f.t): math.dist((f.x, f.y, f.z), (30.0, 40.0, 40.0)) for f in fixes}
    assert sorted(by_second) == [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 15, 16, 17, 18, 19]
    assert all(by_second[s] < 10.0 for s in (0, 1, 2, 3, 4, 15, 16, 17, 18, 19))
    assert all(50.0 < by_second[s] < 70.0 for s in (5, 6, 7, 8, 9))


def test_an_imu_bias_drift_grows_the_gyro_bias_and_ends():
    text = '[[event]]\nat = 2\ntype = "imu-bias-drift"\ngyro_z_deg = 0.01\nduration = 10\n'
    out = _sensor_run(text, 14.0)
    rates = [(t, r.gyro[2]) for t, r in out if isinstance(r, ImuFrame)]

    def mean(a, b):
        xs = [g for t, g in rates if a - 1e-9 <= t < b - 1e-9]
        return sum(xs) / len(xs)

    standard_error = 5 * AUV.sensors.imu.gyro_noise / math.sqrt(0.01) / math.sqrt(100)
    grown = math.radians(0.01) * 9.0  # between the windows' middles, 2.5 s and 11.5 s
    assert mean(11, 12) - mean(2, 3) == pytest.approx(grown, abs=2 * standard_error)
    assert mean(12.5, 14) - mean(0, 2) == pytest.approx(0.0, abs=2 * standard_error)


def test_a_nav_dropout_leaves_only_the_imu_frames():
    out = _sensor_run('[[event]]\nat = 1\ntype = "nav-dropout"\nduration = 2\n', 4.0, depth=0.1)
    during = {type(r) for t, r in out if 1.0 + 1e-9 < t < 3.0 - 1e-9}
    assert during == {ImuFrame}
    assert {type(r) for t, r in out if t > 3.0 + 1e-9} >= {PressureReading, GpsReading}
    assert len(_times(out, ImuFrame)) == 400
