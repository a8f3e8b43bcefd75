"""The 4-DOF model: energy, integration order, steady states, current and thruster lag."""

import math
from dataclasses import replace

import pytest

from auvlink.geo import wrap_angle
from auvlink.vehicle import Damping, load_vehicle
from sitl.dynamics import GRAVITY, VehicleModel, VehicleState

AUV = load_vehicle("auv")
MOVING = VehicleState(0.0, 0.0, 0.0, 0.0, 0.3, 0.8, -0.5, 0.4, 0.6)


def test_free_decay_dissipates_energy_monotonically():
    model = VehicleModel(AUV, MOVING)
    energies = [model.kinetic_energy()]
    for _ in range(2000):
        model.step()
        energies.append(model.kinetic_energy())
    assert all(b < a for a, b in zip(energies, energies[1:], strict=False))
    assert energies[-1] < 0.05 * energies[0]


def test_coriolis_terms_neither_create_nor_destroy_energy():
    zero = Damping(0.0, 0.0)
    ideal = replace(AUV, d11=zero, d22=zero, d33=zero, d44=zero)
    model = VehicleModel(ideal, MOVING)
    e0 = model.kinetic_energy()
    model.advance(20.0)
    assert model.kinetic_energy() == pytest.approx(e0, rel=1e-9)


def _final_state(rate, duration=4.0):
    model = VehicleModel(replace(AUV, physics_rate=rate, thruster_time_constant=0.0), MOVING)
    model.external_force = (120.0, -60.0, 30.0, 25.0)
    model.advance(duration)
    s = model.state
    return [s.x, s.y, s.z, s.psi, s.u, s.v, s.w, s.r]


def test_rk4_error_shrinks_at_fourth_order():
    exact = _final_state(3200.0)
    errors = []
    for rate in (25.0, 50.0):
        approx = _final_state(rate)
        errors.append(max(abs(a - b) for a, b in zip(approx, exact, strict=True)))
    order = math.log2(errors[0] / errors[1])
    assert 3.6 < order < 4.4


def test_surge_reaches_the_speed_where_thrust_balances_drag():
    model = VehicleModel(AUV)
    X = 170.0
    model.external_force = (X, 0.0, 0.0, 0.0)
    model.advance(60.0)
    u = model.state.u
    assert (70.0 + 100.0 * u) * u == pytest.approx(X, rel=1e-6)


def test_vehicle_without_thrust_drifts_with_the_current():
    model = VehicleModel(AUV, VehicleState(0, 0, 0, 0, 1.0, 0, 0, 0, 0))
    model.current = (0.2, -0.1, 0.05)
    model.advance(120.0)
    s = model.state
    north = s.u * math.cos(s.psi) - s.v * math.sin(s.psi)
    east = s.u * math.sin(s.psi) + s.v * math.cos(s.psi)
    assert (north, east, s.w) == pytest.approx((0.2, -0.1, 0.05), abs=1e-6)


def test_still_water_takes_the_same_physics_as_a_vanishing_current():
    """Still water skips the current's terms (the common case, the hot path): it must be the
    limit of the general form, not a different model."""
    runs = []
    for current in ((0.0, 0.0, 0.0), (1e-12, -1e-12, 1e-12)):
        model = VehicleModel(AUV, MOVING)
        model.current = current
        model.command_thrust([80.0, -40.0, 60.0, 20.0, 30.0, -30.0, 10.0, 50.0])
        model.advance(30.0)
        s = model.state
        runs.append([s.x, s.y, s.z, s.psi, s.u, s.v, s.w, s.r])
    assert runs[0] == pytest.approx(runs[1], abs=1e-9)
    assert max(abs(v) for v in runs[0][4:]) > 0.05  # the vehicle moved: the check has teeth


def test_a_weakened_thruster_scales_its_force_and_its_command_stays():
    model = VehicleModel(replace(AUV, thruster_time_constant=0.0))
    command = [100.0, 100.0, 100.0, 100.0, 0, 0, 0, 0]
    model.command_thrust(command)
    model.step()
    full = model.thruster_force()[0]
    model.set_efficiency([0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1])
    model.step()
    assert model.thruster_force()[0] == pytest.approx(0.5 * full)
    assert model.thrust_command == command


def test_thrust_follows_its_command_with_the_vehicle_time_constant():
    model = VehicleModel(AUV)
    tau = AUV.thruster_time_constant
    model.command_thrust([100.0, 100.0, 100.0, 100.0, 0, 0, 0, 0])
    model.advance(tau)
    X = model.thruster_force()[0]
    full = 4 * 100.0 * math.cos(math.radians(45))
    assert X / full == pytest.approx(1 - math.exp(-1), abs=1e-6)


def test_thrust_command_is_clamped_to_the_limit():
    model = VehicleModel(replace(AUV, thruster_time_constant=0.0))
    model.command_thrust([0, 0, 0, 0, 1e4, 1e4, 1e4, 1e4])
    model.step()
    assert model.thruster_force()[2] == pytest.approx(4 * 150.0)


def test_time_is_counted_in_steps_and_does_not_drift():
    model = VehicleModel(AUV)
    model.advance(300.0)
    assert model.t == pytest.approx(300.0, abs=1e-12)


@pytest.mark.parametrize("a", [0.0, 1.0, math.pi, -math.pi, 3 * math.pi, -7.5, 100.0])
def test_wrap_angle_lands_in_minus_pi_to_pi(a):
    w = wrap_angle(a)
    assert -math.pi < w <= math.pi
    assert math.cos(w) == pytest.approx(math.cos(a)) and math.sin(w) == pytest.approx(math.sin(a))


def test_the_specific_force_is_the_acceleration_over_ground_less_gravity():
    """Against a central difference of the earth-frame velocity, rotated into the body frame,
    in a turn with a current (the rotating frame's terms and the current's both count)."""
    model = VehicleModel(AUV, VehicleState(0.0, 0.0, 0.0, 5.0, 0.3, 0.8, 0.2, 0.1, 0.15))
    model.current = (0.2, -0.1, 0.05)
    model.command_thrust([60.0, -20.0, 40.0, 10.0, 30.0, 30.0, 20.0, 20.0])
    model.advance(1.0)

    def earth_velocity(s):
        c, n = math.cos(s.psi), math.sin(s.psi)
        return (s.u * c - s.v * n, s.u * n + s.v * c, s.w)

    before = earth_velocity(model.state)
    model.step()
    fx, fy, fz = model.specific_force()
    psi = model.state.psi
    model.step()
    after = earth_velocity(model.state)
    h2 = 2.0 * model.h
    an, ae, ad = ((a - b) / h2 for a, b in zip(after, before, strict=True))
    c, n = math.cos(psi), math.sin(psi)
    assert fx == pytest.approx(an * c + ae * n, abs=1e-4)
    assert fy == pytest.approx(-an * n + ae * c, abs=1e-4)
    assert fz == pytest.approx(ad - GRAVITY, abs=1e-4)


def test_at_rest_the_specific_force_is_minus_g():
    assert VehicleModel(AUV).specific_force() == (0.0, 0.0, -GRAVITY)
