"""The 4-DOF vehicle model (surge, sway, heave, yaw) in Fossen's form, integrated by fixed-step RK4.

    m11 u' - m22 v r + d11(u_r) u_r = X
    m22 v' + m11 u r + d22(v_r) v_r = Y
    m33 w'           + d33(w_r) w_r = Z - B_net
    m44 r' + (m22 - m11) u v + d44(r) r = N

with u_r, v_r, w_r the velocity relative to the water (an earth-frame current rotated into the
body frame) and the kinematics of eq. (7). REFERENCES.md explains the paper's sign slips that
this form fixes. The code is written with scalar floats on purpose: it is the hot path of every
closed-loop run, and tiny numpy arrays cost about a microsecond per operation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auvlink.vehicle import VehicleParams


@dataclass(frozen=True)
class VehicleState:
    """Ground truth: earth-frame pose (NED, z down, yaw from north) and body-frame velocity."""

    t: float
    x: float
    y: float
    z: float
    psi: float
    u: float
    v: float
    w: float
    r: float


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


class VehicleModel:
    """Rigid-body model plus thrusters; holds its state and advances it in physics steps."""

    def __init__(self, params: VehicleParams, state: VehicleState | None = None) -> None:
        self.params = params
        self.h = 1.0 / params.physics_rate
        s = state or VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.t = s.t
        self._s = [s.x, s.y, s.z, s.psi, s.u, s.v, s.w, s.r]
        self.current = (0.0, 0.0, 0.0)
        self._cols = [t.generalised_force() for t in params.thrusters]
        n = len(params.thrusters)
        self.thrust_command = [0.0] * n
        self.thrust = [0.0] * n
        self.efficiency = [1.0] * n
        self.external_force = (0.0, 0.0, 0.0, 0.0)
        self._set_lag()

    def _set_lag(self) -> None:
        tau = self.params.thruster_time_constant
        self._lag = 1.0 if tau <= 0.0 else 1.0 - math.exp(-self.h / tau)

    def set_params(self, params: VehicleParams) -> None:
        """Change mass or damping mid-run (the paper's +20 %); the state is kept."""
        if len(params.thrusters) != len(self.params.thrusters):
            raise ValueError("a parameter change cannot add or remove thrusters")
        self.params = params
        self._cols = [t.generalised_force() for t in params.thrusters]
        self._set_lag()

    @property
    def state(self) -> VehicleState:
        return VehicleState(self.t, *self._s)

    def set_state(self, state: VehicleState) -> None:
        self.t = state.t
        self._s = [state.x, state.y, state.z, state.psi, state.u, state.v, state.w, state.r]

    def displace(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, dpsi: float = 0.0):
        """Move the vehicle instantly (the paper's 15 m heave step)."""
        s = self._s
        s[0] += dx
        s[1] += dy
        s[2] += dz
        s[3] = wrap_angle(s[3] + dpsi)

    def command_thrust(self, newtons: list[float]) -> None:
        """Set each thruster's commanded thrust (N), clamped to its limit."""
        if len(newtons) != len(self.thrust_command):
            raise ValueError(f"expected {len(self.thrust_command)} thrust values")
        cmd = self.thrust_command
        for i, (t, f) in enumerate(zip(self.params.thrusters, newtons, strict=True)):
            m = t.max_thrust
            cmd[i] = m if f > m else (-m if f < -m else f)

    def thruster_force(self) -> tuple[float, float, float, float]:
        """Generalised force (X, Y, Z, N) the thrusters produce now."""
        X = Y = Z = N = 0.0
        for (cx, cy, cz, cn), f, e in zip(self._cols, self.thrust, self.efficiency, strict=True):
            f *= e
            X += cx * f
            Y += cy * f
            Z += cz * f
            N += cn * f
        return X, Y, Z, N

    def advance(self, duration: float) -> None:
        """Integrate for ``duration`` seconds in whole physics steps (at least one)."""
        n = max(1, round(duration / self.h))
        for _ in range(n):
            self.step()

    def step(self) -> None:
        """One RK4 step of length h with thrust held constant over it (zero-order hold)."""
        lag = self._lag
        thrust = self.thrust
        for i, c in enumerate(self.thrust_command):
            thrust[i] += lag * (c - thrust[i])
        X, Y, Z, N = self.thruster_force()
        ex, ey, ez, en = self.external_force
        X += ex
        Y += ey
        Z += ez - self.params.net_buoyancy
        N += en
        h = self.h
        x, y, z, p, u, v, w, r = self._s
        f = self._derivative
        k1 = f(p, u, v, w, r, X, Y, Z, N)
        hh = 0.5 * h
        k2 = f(
            p + hh * k1[3],
            u + hh * k1[4],
            v + hh * k1[5],
            w + hh * k1[6],
            r + hh * k1[7],
            X,
            Y,
            Z,
            N,
        )
        k3 = f(
            p + hh * k2[3],
            u + hh * k2[4],
            v + hh * k2[5],
            w + hh * k2[6],
            r + hh * k2[7],
            X,
            Y,
            Z,
            N,
        )
        k4 = f(
            p + h * k3[3],
            u + h * k3[4],
            v + h * k3[5],
            w + h * k3[6],
            r + h * k3[7],
            X,
            Y,
            Z,
            N,
        )
        h6 = h / 6.0
        self._s = [
            s0 + h6 * (a + 2.0 * b + 2.0 * c + d)
            for s0, a, b, c, d in zip(self._s, k1, k2, k3, k4, strict=True)
        ]
        self._s[3] = wrap_angle(self._s[3])
        self.t += h

    def _derivative(self, p, u, v, w, r, X, Y, Z, N):
        P = self.params
        c, s = math.cos(p), math.sin(p)
        cx, cy, cz = self.current
        ur = u - (c * cx + s * cy)
        vr = v - (-s * cx + c * cy)
        wr = w - cz
        d11, d22, d33, d44 = P.d11, P.d22, P.d33, P.d44
        m11, m22 = P.m11, P.m22
        return (
            u * c - v * s,
            u * s + v * c,
            w,
            r,
            (X + m22 * v * r - (d11.linear + d11.quadratic * abs(ur)) * ur) / m11,
            (Y - m11 * u * r - (d22.linear + d22.quadratic * abs(vr)) * vr) / m22,
            (Z - (d33.linear + d33.quadratic * abs(wr)) * wr) / P.m33,
            (N - (m22 - m11) * u * v - (d44.linear + d44.quadratic * abs(r)) * r) / P.m44,
        )

    def kinetic_energy(self) -> float:
        """Kinetic energy of body-frame motion (added mass included); Coriolis terms keep it."""
        P = self.params
        _, _, _, _, u, v, w, r = self._s
        return 0.5 * (P.m11 * u * u + P.m22 * v * v + P.m33 * w * w + P.m44 * r * r)
