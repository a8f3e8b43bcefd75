"""The flight modes flown in closed loop with the real model: the commander's setpoint, the
controller mixing loops and pilot forces per axis, thrust back into the 4-DOF dynamics.

Properties checked are the ArduSub ones: in MANUAL the sticks push, in STABILIZE the heading
holds while the sticks push, ALT_HOLD adds depth, POSHOLD holds a point the sticks move,
SURFACE rises with the horizontal left to the pilot, GUIDED follows velocity targets and
stops when they are not renewed.
"""

import math

import pytest

from autopilot.core.modes.guided import VELOCITY_TIMEOUT_S, GuidedTarget
from autopilot.mavlink.onboard import Onboard
from auvlink.geo import wrap_angle
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from sitl.dynamics import VehicleModel, VehicleState

RATE = 100.0
H = 1.0 / RATE


class Flight:
    """Commander, controller and model in one loop at 100 Hz (400 Hz physics)."""

    def __init__(self, depth: float = 20.0, psi: float = 0.3, current=(0.0, 0.0, 0.0)):
        vehicle = load_vehicle("auv")
        self.v = Onboard.build(vehicle, rate_hz=RATE)
        self.model = VehicleModel(vehicle, VehicleState(0.0, 0.0, 0.0, depth, psi, 0, 0, 0, 0))
        self.model.current = current
        self.c = self.v.commander
        self.t = 0.0
        self.v.failsafes.fix_received(0.0)
        self.v.controller.reset(self.fix())
        self.c.observe((0.0, 0.0, depth, psi))

    def fix(self) -> NavFix:
        s = self.model.state
        return NavFix(s.t, s.x, s.y, s.z, s.psi)

    def arm(self, mode: Mode) -> None:
        assert self.c.set_mode(mode).accepted
        assert self.c.arm().accepted

    def fly(self, seconds: float, sticks=None):
        """Fly; ``sticks`` (forward, lateral, throttle, yaw) held as RC channels."""
        states = []
        for _ in range(round(seconds * RATE)):
            if sticks is not None:
                self.c.pilot.rc_override(
                    {5: sticks[0], 6: sticks[1], 3: sticks[2], 4: sticks[3]}, self.t
                )
            fix = self.fix()
            ref = self.c.reference(self.t, fix)
            out = (
                self.v.controller.observe(fix)
                if ref is None
                else self.v.controller.update(fix, ref, self.c.pilot_forces)
            )
            self.c.observe(out.position)
            self.model.command_thrust(list(out.thrust))
            self.model.advance(H)
            self.t += H
            states.append(self.model.state)
        return states


def test_manual_full_forward_stick_pushes_forward_and_neutral_is_no_thrust():
    f = Flight(psi=0.0)
    f.arm(Mode.MANUAL)
    still = f.fly(2.0)
    assert max(abs(s.u) for s in still) < 1e-6  # neutral sticks: nothing moves
    pushed = f.fly(20.0, sticks=(1.0, 0.0, 0.0, 0.0))
    assert pushed[-1].u > 0.5 and abs(pushed[-1].v) < 0.05  # forward, not sideways


def test_stabilize_holds_the_heading_while_the_pilot_pushes_sideways():
    f = Flight(psi=0.3)
    f.arm(Mode.STABILIZE)
    states = f.fly(30.0, sticks=(0.0, 0.8, 0.0, 0.0))
    assert states[-1].v > 0.3  # the pilot's lateral force moves it
    assert max(abs(wrap_angle(s.psi - 0.3)) for s in states) < 0.01


def test_stabilize_yaw_stick_turns_at_pilot_yaw_rate_then_holds_where_it_stopped():
    f = Flight(psi=0.0)
    f.arm(Mode.STABILIZE)
    f.fly(20.0, sticks=(0.0, 0.0, 0.0, 1.0))  # 15 deg/s for 20 s: 300 deg around
    assert f.c.last_reference.vel[3] == pytest.approx(math.radians(15.0), rel=1e-3)
    f.fly(10.0, sticks=(0.0, 0.0, 0.0, 0.0))
    held = f.c.last_reference.pos[3]
    later = f.fly(20.0)
    assert all(abs(wrap_angle(s.psi - held)) < 0.01 for s in later)


def test_alt_hold_keeps_depth_while_the_pilot_drives_and_the_throttle_moves_it():
    f = Flight(depth=20.0)
    f.arm(Mode.ALT_HOLD)
    driven = f.fly(30.0, sticks=(1.0, 0.0, 0.0, 0.0))
    assert driven[-1].u > 0.5
    assert max(abs(s.z - 20.0) for s in driven) < 0.05
    f.fly(10.0, sticks=(0.0, 0.0, 1.0, 0.0))  # full up: PILOT_SPEED_UP 0.5 m/s for 10 s
    assert f.c.last_reference.pos[2] == pytest.approx(20.0 - 5.0 + 0.25, abs=0.3)  # less the ramp
    f.fly(30.0)
    assert f.model.state.z == pytest.approx(f.c.last_reference.pos[2], abs=0.05)


def test_alt_hold_flies_to_a_depth_target_and_a_heading_target():
    f = Flight(depth=5.0, psi=0.0)
    f.arm(Mode.ALT_HOLD)
    assert f.c.depth_target(12.0).accepted
    assert f.c.heading_target(math.radians(90.0)).accepted
    f.fly(60.0)
    s = f.model.state
    assert s.z == pytest.approx(12.0, abs=0.05) and s.psi == pytest.approx(math.pi / 2, abs=0.01)
    assert not f.c.depth_target(5000.0).accepted  # beyond the vehicle's depth


def test_poshold_holds_in_a_current_and_the_sticks_move_the_point_in_the_body_frame():
    f = Flight(psi=math.pi / 2, current=(0.2, 0.0, 0.0))  # facing east, current to the north
    f.arm(Mode.POSHOLD)
    held = f.fly(40.0)
    assert max(math.hypot(s.x, s.y) for s in held[1000:]) < 0.05
    f.fly(10.0, sticks=(1.0, 0.0, 0.0, 0.0))  # forward is east here
    f.fly(20.0)
    s = f.model.state
    assert s.y > 3.0 and abs(s.x) < 0.2


def test_surface_rises_at_the_pilot_ascent_speed_and_holds_the_heading():
    f = Flight(depth=10.0, psi=1.0)
    f.arm(Mode.SURFACE)
    states = f.fly(40.0)
    assert states[-1].z == pytest.approx(0.0, abs=0.05)
    assert min(-s.w for s in states) > -0.01 and max(-s.w for s in states) < 0.55
    assert max(abs(wrap_angle(s.psi - 1.0)) for s in states) < 0.01


def test_guided_velocity_target_moves_then_stops_when_not_renewed():
    """The velocity-to-origin defect: a velocity-only target (position fields 0, as MAVSDK
    and scripts send it) must move the vehicle at that velocity, not send it to the origin."""
    f = Flight(depth=8.0)
    f.arm(Mode.GUIDED)
    f.fly(1.0)
    assert f.c.guided(GuidedTarget(velocity=(0.3, 0.0, 0.0)), now=f.t).accepted
    moving = f.fly(VELOCITY_TIMEOUT_S - 0.5)
    assert moving[-1].u == pytest.approx(0.3, abs=0.1)
    assert all(abs(s.z - 8.0) < 0.05 for s in moving)  # not toward the surface at the origin
    f.fly(15.0)  # not renewed: it brakes and holds
    stopped = f.fly(5.0)
    assert max(abs(s.u) for s in stopped) < 0.01
    assert stopped[-1].x > 0.5


def test_guided_position_with_velocity_chases_a_moving_target():
    f = Flight(depth=5.0)
    f.arm(Mode.GUIDED)
    assert f.c.guided(GuidedTarget(position=(0.0, 0.0, 5.0), velocity=(0.0, 0.2, 0.0))).accepted
    states = f.fly(60.0)
    assert states[-1].y == pytest.approx(0.2 * 60.0, abs=0.5)
    assert states[-1].v == pytest.approx(0.2, abs=0.02)


@pytest.mark.parametrize(
    "target",
    [
        GuidedTarget(position=(math.nan, 0.0, 1.0)),
        GuidedTarget(velocity=(math.inf, 0.0, 0.0)),
        GuidedTarget(position=(0.0, 0.0, 9000.0)),
        GuidedTarget(position=(1e6, 0.0, 1.0)),
    ],
)
def test_a_target_it_cannot_fly_is_refused_and_the_flight_goes_on(target):
    f = Flight(depth=5.0)
    f.arm(Mode.GUIDED)
    assert f.c.guided(GuidedTarget(velocity=(0.2, 0.0, 0.0)), now=0.0).accepted
    f.fly(1.0)
    before = f.c.last_reference.vel
    assert not f.c.guided(target, now=f.t).accepted
    f.fly(0.5)
    assert f.c.last_reference.vel[0] == pytest.approx(before[0], abs=0.01)
