"""A model of the contract with a known nonlinear critical speed: the Bautin (generalized Hopf) normal form.

In polar coordinates ``x = r cos theta``, ``y = r sin theta`` the state obeys

    r'     = mu(V) r + c r^3 - d r^5,      mu(V) = a (V - V_h)
    theta' = omega

(``a`` [1/(s m/s)], ``c`` [1/(s m^2)], ``d`` [1/(s m^4)] > 0, ``omega`` [rad/s]). The centred state loses stability
at ``V_h`` (eigenvalues ``mu +- i omega``), and the Hopf point is subcritical (``c > 0``). The cycles are the circles
``r^2 = (c +- sqrt(c^2 + 4 d mu)) / (2 d)``: the inner one unstable, the outer one stable. They meet at the fold

    V_fold = V_h - c^2 / (4 a d),      r_fold = sqrt(c / (2 d)),

the model's nonlinear critical speed, in closed form with its derivatives. The single "wheelset" shift is ``x``, so
the cycle's amplitude is ``r``; the period is ``2 pi / omega`` on every cycle.
"""

from __future__ import annotations

import jax.numpy as jnp

import jaxrail as jr


class BautinModel(jr.AbstractVehicleModel):
    hopf_speed: jnp.ndarray
    rate: jnp.ndarray
    cubic: jnp.ndarray
    quintic: jnp.ndarray
    omega: jnp.ndarray

    def __init__(self, hopf_speed=100.0, rate=0.1, cubic=4.0e5, quintic=2.0e10, omega=12.0):
        f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731
        self.hopf_speed, self.rate, self.cubic, self.quintic, self.omega = (
            f(hopf_speed), f(rate), f(cubic), f(quintic), f(omega))

    speed_structure = False

    @property
    def state_names(self):
        return ("x", "y")

    @property
    def n_wheelsets(self):
        return 1

    @property
    def flange_clearance(self):
        return jnp.asarray(0.01)

    def vector_field(self, t, state, args):
        V = jr.models.base.as_solver_args(args).speed_at(t)
        x, y = state
        r2 = x * x + y * y
        g = self.rate * (V - self.hopf_speed) + self.cubic * r2 - self.quintic * r2 * r2
        return jnp.stack([g * x - self.omega * y, g * y + self.omega * x])

    def lateral_shifts(self, t, state, args):
        return state[:1]

    def diagnostics(self, t, state, args):
        return jr.Diagnostics(y=state[:1], YQ=jnp.zeros(1), lateral_acceleration=jnp.zeros(()),
                              traction=jnp.full((), jnp.nan))

    def initial_state(self, y0_lateral=0.0, yaw=0.0, lateral_velocity=0.0):
        return jnp.stack([-jnp.asarray(y0_lateral, dtype=float), jnp.zeros(())])

    # the closed forms of the module docstring
    def fold_speed(self):
        return self.hopf_speed - self.cubic**2 / (4 * self.rate * self.quintic)

    def fold_amplitude(self):
        return jnp.sqrt(self.cubic / (2 * self.quintic))

    def cycle_amplitudes(self, speed):
        """Inner (unstable) and outer (stable) cycle radius [m] at ``speed`` (NaN where there is none)."""
        mu = self.rate * (speed - self.hopf_speed)
        disc = jnp.sqrt(self.cubic**2 + 4 * self.quintic * mu)
        return jnp.sqrt((self.cubic - disc) / (2 * self.quintic)), jnp.sqrt((self.cubic + disc) / (2 * self.quintic))
