"""The 4-DOF vehicle model (surge, sway, heave, yaw) in Fossen's form, integrated by fixed-step RK4.

In velocity relative to the water, nu_r = nu - R(psi)^T V_c for an earth-fixed current V_c:

    m11 u_r' - m22 v_r r + d11(u_r) u_r = X
    m22 v_r' + m11 u_r r + d22(v_r) v_r = Y
    m33 w_r'             + d33(w_r) w_r = Z - B_net
    m44 r'  + (m22 - m11) u_r v_r + d44(r) r = N

(Fossen's constant-current form: added-mass and damping forces come from the motion through the
water), with the kinematics of eq. (7) on the velocity over ground. The state keeps the velocity
over ground, whose body-frame derivative adds the rotation of the current, (r v_c, -r u_c).
The paper's eq. (20) has sign slips in the Coriolis terms; this is the standard form for
diagonal mass and damping matrices (Fossen, Handbook of Marine Craft Hydrodynamics and Motion
Control, 2011). The code uses scalar floats
on purpose: it is the hot path of every closed-loop run, and tiny numpy arrays cost about a
microsecond per operation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from auvlink.geo import wrap_angle
from auvlink.vehicle import VehicleParams

GRAVITY = 9.80665
"""m/s^2, standard gravity: what an accelerometer at rest reads, upwards (z = -g in FRD)."""


class VehicleState:
    """Ground truth: earth-frame pose (NED, z down, yaw from north) and body-frame velocity.

    Made on every control tick: a slotted class with its own ``__init__``, not a dataclass,
    whose generated ``__init__`` mypyc calls as a Python function; interpreted, both cost the
    same."""

    __slots__ = ("t", "x", "y", "z", "psi", "u", "v", "w", "r")

    def __init__(
        self, t: float, x: float, y: float, z: float, psi: float,
        u: float, v: float, w: float, r: float,
    ) -> None:  # fmt: skip
        self.t = t
        self.x = x
        self.y = y
        self.z = z
        self.psi = psi
        self.u = u
        self.v = v
        self.w = w
        self.r = r


StateVector = tuple[float, float, float, float, float, float, float, float]
"""The integrated state x, y, z, psi, u, v, w, r (a fixed-length tuple: compiled, unboxed)."""


class VehicleModel:
    """Rigid-body model plus thrusters; holds its state and advances it in physics steps."""

    params: VehicleParams

    def __init__(self, params: VehicleParams, state: VehicleState | None = None) -> None:
        self.h = 1.0 / params.physics_rate
        s = state or VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self._t0, self._steps = s.t, 0
        self._s: StateVector = (s.x, s.y, s.z, s.psi, s.u, s.v, s.w, s.r)
        self.current = (0.0, 0.0, 0.0)
        n = len(params.thrusters)
        self.thrust_command = [0.0] * n
        self.efficiency = [1.0] * n
        self.external_force = (0.0, 0.0, 0.0, 0.0)
        self._tau = (0.0, 0.0, 0.0, 0.0)
        self._tau_cmd = (0.0, 0.0, 0.0, 0.0)
        self.set_params(params)

    def set_params(self, params: VehicleParams) -> None:
        """Change mass or damping mid-run (the paper's +20 %); the state is kept."""
        if hasattr(self, "params") and len(params.thrusters) != len(self.params.thrusters):
            raise ValueError("a parameter change cannot add or remove thrusters")
        self.params = params
        self._cols = [t.generalised_force() for t in params.thrusters]
        self._limits = [t.max_thrust for t in params.thrusters]
        self._fold_efficiency()
        tau = params.thruster_time_constant
        self._lag = 1.0 if tau <= 0.0 else 1.0 - math.exp(-self.h / tau)
        self._body = _RigidBody(params)

    @property
    def t(self) -> float:
        """Simulation time, counted in whole steps so that it never drifts."""
        return self._t0 + self._steps * self.h

    @property
    def state(self) -> VehicleState:
        x, y, z, p, u, v, w, r = self._s
        return VehicleState(self.t, x, y, z, p, u, v, w, r)

    def set_state(self, state: VehicleState) -> None:
        self._t0, self._steps = state.t, 0
        self._s = (state.x, state.y, state.z, state.psi, state.u, state.v, state.w, state.r)

    def displace(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, dpsi: float = 0.0):
        """Move the vehicle instantly (the paper's 15 m heave step)."""
        x, y, z, p, u, v, w, r = self._s
        self._s = (x + dx, y + dy, z + dz, wrap_angle(p + dpsi), u, v, w, r)

    def command_thrust(self, newtons: Sequence[float]) -> None:
        """Set each thruster's commanded thrust (N), clamped to its limit."""
        if len(newtons) != len(self.thrust_command):
            raise ValueError(f"expected {len(self.thrust_command)} thrust values")
        self.thrust_command[:] = cmd = [
            m if f > m else (-m if f < -m else f)
            for f, m in zip(newtons, self._limits)  # noqa: B905 - length checked above
        ]
        self._tau_cmd = self._force_of(cmd)

    def set_efficiency(self, efficiency: list[float]) -> None:
        """Scale each thruster's output: 0 is a failed thruster, 0.5 a weakened one."""
        if len(efficiency) != len(self.efficiency):
            raise ValueError(f"expected {len(self.efficiency)} efficiency values")
        self.efficiency = list(efficiency)
        self._fold_efficiency()
        self._tau_cmd = self._force_of(self.thrust_command)

    def _fold_efficiency(self) -> None:
        """The force each newton of command gives, efficiency included (read every tick)."""
        self._effective = [
            (cx * e, cy * e, cz * e, cn * e)
            for (cx, cy, cz, cn), e in zip(self._cols, self.efficiency, strict=True)
        ]

    def _force_of(self, thrust: list[float]) -> tuple[float, float, float, float]:
        X = Y = Z = N = 0.0
        for (cx, cy, cz, cn), f in zip(self._effective, thrust):  # noqa: B905 - one per thruster
            X += cx * f
            Y += cy * f
            Z += cz * f
            N += cn * f
        return X, Y, Z, N

    def thruster_force(self) -> tuple[float, float, float, float]:
        """Generalised force (X, Y, Z, N) the thrusters produce now.

        Thrust lags its command through a first-order filter; the force is linear in thrust,
        so the force itself is the filtered state (four numbers instead of one per thruster).
        """
        return self._tau

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` seconds in whole physics steps (at least one)."""
        self.run_steps(max(1, round(duration / self.h)))

    def step(self) -> None:
        """One RK4 step of length h with thrust held constant over it (zero-order hold)."""
        self.run_steps(1)

    def run_steps(self, n: int) -> None:
        """``n`` RK4 steps of length h, thrust held over each (zero-order hold), its command
        reached through the first-order lag one step at a time. The hot loop of the simulator:
        everything the steps share is read once."""
        lag = self._lag
        X, Y, Z, N = self._tau
        cX, cY, cZ, cN = self._tau_cmd
        ex, ey, ez, en = self.external_force
        ez -= self.params.net_buoyancy
        h = self.h
        hh, h6 = 0.5 * h, h / 6.0
        x, y, z, p, u, v, w, r = self._s
        body = self._body
        cur: tuple[float, float, float] | None = self.current
        if cur == (0.0, 0.0, 0.0):
            cur = None
        for _ in range(n):
            X += lag * (cX - X)
            Y += lag * (cY - Y)
            Z += lag * (cZ - Z)
            N += lag * (cN - N)
            FX, FY, FZ, FN = X + ex, Y + ey, Z + ez, N + en
            a1, b1, c1, d1, e1, f1, g1, k1 = body.derivative(p, u, v, w, r, FX, FY, FZ, FN, cur)
            a2, b2, c2, d2, e2, f2, g2, k2 = body.derivative(
                p + hh * d1, u + hh * e1, v + hh * f1, w + hh * g1, r + hh * k1,
                FX, FY, FZ, FN, cur,
            )  # fmt: skip
            a3, b3, c3, d3, e3, f3, g3, k3 = body.derivative(
                p + hh * d2, u + hh * e2, v + hh * f2, w + hh * g2, r + hh * k2,
                FX, FY, FZ, FN, cur,
            )  # fmt: skip
            a4, b4, c4, d4, e4, f4, g4, k4 = body.derivative(
                p + h * d3, u + h * e3, v + h * f3, w + h * g3, r + h * k3, FX, FY, FZ, FN, cur
            )
            p += h6 * (d1 + 2.0 * (d2 + d3) + d4)
            if p > math.pi or p <= -math.pi:
                p = wrap_angle(p)
            x += h6 * (a1 + 2.0 * (a2 + a3) + a4)
            y += h6 * (b1 + 2.0 * (b2 + b3) + b4)
            z += h6 * (c1 + 2.0 * (c2 + c3) + c4)
            u += h6 * (e1 + 2.0 * (e2 + e3) + e4)
            v += h6 * (f1 + 2.0 * (f2 + f3) + f4)
            w += h6 * (g1 + 2.0 * (g2 + g3) + g4)
            r += h6 * (k1 + 2.0 * (k2 + k3) + k4)
        self._tau = (X, Y, Z, N)
        self._s = (x, y, z, p, u, v, w, r)
        self._steps += n

    def specific_force(self) -> tuple[float, float, float]:
        """What an accelerometer at the origin of the body frame reads now (m/s^2, body FRD):
        the acceleration over ground less gravity, with roll = pitch = 0. The state's velocity
        is in the rotating body frame, so the acceleration is (u' - r v, v' + r u, w'); at rest
        the reading is (0, 0, -g). Evaluated at the state, the thrust and the current in force
        (one call of the model's derivative)."""
        _, _, _, p, u, v, w, r = self._s
        X, Y, Z, N = self._tau
        ex, ey, ez, en = self.external_force
        cur = None if self.current == (0.0, 0.0, 0.0) else self.current
        _, _, _, _, du, dv, dw, _ = self._body.derivative(
            p, u, v, w, r, X + ex, Y + ey, Z + ez - self.params.net_buoyancy, N + en, cur
        )
        return (du - r * v, dv + r * u, dw - GRAVITY)

    def kinetic_energy(self) -> float:
        """Kinetic energy of body-frame motion (added mass included); Coriolis terms keep it."""
        P = self.params
        _, _, _, _, u, v, w, r = self._s
        return 0.5 * (P.m11 * u * u + P.m22 * v * v + P.m33 * w * w + P.m44 * r * r)


class _RigidBody:
    """The state derivative, the parameters it reads as plain float attributes: a method on a
    class of its own compiles (mypyc) to a native call on unboxed floats, where a closure over
    bound locals stays a Python call; interpreted, both cost the same."""

    def __init__(self, P: VehicleParams) -> None:
        self.m11, self.m22 = P.m11, P.m22
        self.l11, self.q11 = P.d11.linear, P.d11.quadratic
        self.l22, self.q22 = P.d22.linear, P.d22.quadratic
        self.l33, self.q33 = P.d33.linear, P.d33.quadratic
        self.l44, self.q44 = P.d44.linear, P.d44.quadratic
        self.m21 = P.m22 - P.m11
        self.i11, self.i22, self.i33, self.i44 = 1.0 / P.m11, 1.0 / P.m22, 1.0 / P.m33, 1.0 / P.m44

    def derivative(
        self, p: float, u: float, v: float, w: float, r: float,
        X: float, Y: float, Z: float, N: float, current: tuple[float, float, float] | None,
    ) -> tuple[float, float, float, float, float, float, float, float]:  # fmt: skip
        """``current`` (north, east, down) or None in still water: the common case skips
        its terms (~4 % of a closed-loop run)."""
        c, s = math.cos(p), math.sin(p)
        if current is None:
            uc = vc = 0.0
            ur, vr, wr = u, v, w
        else:
            cx, cy, cz = current
            uc = c * cx + s * cy
            vc = c * cy - s * cx
            ur, vr, wr = u - uc, v - vc, w - cz
        return (
            u * c - v * s,
            u * s + v * c,
            w,
            r,
            (X + self.m22 * vr * r - (self.l11 + self.q11 * abs(ur)) * ur) * self.i11 + r * vc,
            (Y - self.m11 * ur * r - (self.l22 + self.q22 * abs(vr)) * vr) * self.i22 - r * uc,
            (Z - (self.l33 + self.q33 * abs(wr)) * wr) * self.i33,
            (N - self.m21 * ur * vr - (self.l44 + self.q44 * abs(r)) * r) * self.i44,
        )
