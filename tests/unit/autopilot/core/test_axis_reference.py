"""One axis' reference: limits respected, targets reached without overshoot, bounds kept."""

import math

import pytest

from autopilot.core.axis_reference import AxisReference

DT = 0.01


def run(ref: AxisReference, seconds: float) -> list[tuple[float, float, float]]:
    return [ref.step(DT) for _ in range(round(seconds / DT))]


def test_a_rate_is_reached_within_the_acceleration_limit_and_kept():
    ref = AxisReference(0.0, max_speed=0.5, max_acc=0.2)
    ref.command_rate(0.4)
    samples = run(ref, 5.0)
    assert max(abs(a) for _, _, a in samples) <= 0.2 + 1e-12
    assert samples[-1][1] == pytest.approx(0.4)
    assert samples[round(1.0 / DT)][1] == pytest.approx(0.2, abs=0.01)  # 0.2 m/s^2 for 1 s
    ref.command_rate(9.0)
    assert max(v for _, v, _ in run(ref, 10.0)) == pytest.approx(0.5)  # clamped to the speed


@pytest.mark.parametrize("distance", [0.05, 1.0, 20.0])
def test_a_target_is_reached_without_overshoot(distance):
    ref = AxisReference(0.0, max_speed=0.5, max_acc=0.2)
    ref.command_target(distance)
    samples = run(ref, 80.0)
    assert max(p for p, _, _ in samples) <= distance + 1e-3
    assert samples[-1][0] == pytest.approx(distance, abs=1e-3)
    assert max(abs(v) for _, v, _ in samples) <= 0.5 + 1e-12


def test_velocity_and_acceleration_are_the_derivatives_of_position():
    ref = AxisReference(0.0, max_speed=0.5, max_acc=0.2)
    ref.command_target(3.0)
    samples = run(ref, 20.0)
    for (p0, v0, _), (p1, v1, a1) in zip(samples, samples[1:], strict=False):
        assert (p1 - p0) / DT == pytest.approx((v0 + v1) / 2, abs=1e-9)
        assert (v1 - v0) / DT == pytest.approx(a1, abs=1e-9)


def test_a_bound_stops_the_reference():
    depth = AxisReference(2.0, max_speed=0.5, max_acc=0.5, bounds=(0.0, 100.0))
    depth.command_rate(-0.5)  # ascend
    samples = run(depth, 20.0)
    assert min(p for p, _, _ in samples) == 0.0 and samples[-1][1] == 0.0
    depth.command_target(500.0)
    assert depth.target == 100.0


def test_an_angle_turns_the_short_way_round():
    psi = AxisReference(math.radians(170), max_speed=0.3, max_acc=0.2, wrap=True)
    psi.command_target(math.radians(-170))
    samples = run(psi, 10.0)
    assert all(v >= 0.0 for _, v, _ in samples)  # clockwise through 180, 20 deg, not 340
    assert samples[-1][0] == pytest.approx(math.radians(-170), abs=1e-3)


def test_a_moving_target_is_tracked_at_its_speed():
    ref = AxisReference(0.0, max_speed=1.0, max_acc=0.5)
    ref.command_target(2.0, velocity=0.3)
    run(ref, 30.0)
    assert ref.vel == pytest.approx(0.3, abs=1e-3)
    assert ref.pos == pytest.approx(ref.target, abs=0.01)
