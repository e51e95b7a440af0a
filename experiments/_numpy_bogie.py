"""An independent NumPy model of a bogie vehicle (a body on bogie frames on elastically guided wheelsets), for the
numpy/scipy baselines of ``bench_bogie.py`` and the check ``tests/test_bogie_numpy.py``.

Written by hand from the equations of ``docs/suspensions.md`` (no autodiff, no jaxrail code): the coordinates
``Q = (y_c, phi_c, psi_c, y_b.., psi_b.., y_w.., psi_w..)`` (absolute, ``y`` to the right), the state
``(Q, Q', F_0 .. F_(nb-1))`` with one yaw-damper force per bogie, the mass matrix
``diag(m_c, I_cx, I_cz, m_b.., I_bz.., m_w.., I_wz..)``.

- The suspension is linear in ``Q`` (small angles, linear springs and dampers): its stiffness and damping
  matrices are ``sum k g g^T`` over the deflection rows ``g`` of the docs (secondary lateral ``ds_j``, relative yaw
  ``th_j``, primary lateral ``dp_i`` and yaw ``dpsi_i``, the body's roll on the secondary vertical springs and
  the anti-roll bar, less the overturning term ``m_c g (h_c - h_s)``), assembled once.
- Yaw dampers: ``Q_yd = -2 b_yd F_j`` on ``psi_bj`` and ``+2 b_yd sum F_j`` on ``psi_c``;
  ``dF_j/dT = k_yd (b_yd th_j' - F_j / c_yd)`` (``c_yd = 0``: ``dF_j/dT = -F_j / 1 ms``).
- Each wheelset's own nonlinear forces (vectorized over the wheelsets): the circular contact geometry in closed
  form (Newton on the two circle-circle constraints, slopes by the implicit-function theorem), heave
  ``w = -height(y)`` and roll ``phi = roll(y)`` at the shift ``y = -y_w``; the primary vertical springs and
  dampers with preload ``F_p = Q_0 - m_w g/2`` and the wheelset's gravity, chained through the constraint; the
  deadband flange spring; the creepages (46,13) with the constraint's roll and heave rates; the normal forces
  from the vertical and roll equilibrium (two passes); free rolling (one Newton step); Chartet's law (46,19) on
  a circular Hertz patch with Kalker's ``C11``, ``C22`` of a circle (the default creep law and patch of
  ``jr.SuspendedModel``).

Linear state matrix: the suspension part is exact; each wheelset's forces are linearized by central differences
(Richardson-extrapolated) at the centred state (their rate terms are ``D0 + D1 / V``, separated from two speeds,
so ``state_matrix(V)`` is an assembly without new contact evaluations). Scope: straight perfect rigid track, no
gyroscopic or spin terms.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

G_ACC = 9.81


class NumpyBogie:
    """``rhs(t, x, V)`` (for ``solve_ivp``), ``state_matrix(V)`` and ``critical_speed(speeds)`` of a bogie vehicle.

    ``veh``: a ``jr.BogieVehicle`` (only its field values are read); ``c11``, ``c22``: Kalker's coefficients of
    the circular patch; ``flange_stiffness`` [N/m] and its clearance [m] (default the vehicle's half clearance);
    ``wheelsets``: the :attr:`wheelset_linearization` of another instance with the same wheelset, contact and
    primary vertical data (skips the central differences, e.g. in a loop over suspension parameters).
    """

    def __init__(self, veh, c11, c22, flange_stiffness=2.0e7, flange_clearance=None, wheelsets=None):
        f = lambda name: np.asarray(getattr(veh, name), dtype=float)  # noqa: E731
        lb, xk = f("bogie_positions"), f("bogie_axle_positions")
        self.nb, npb = lb.size, xk.size
        self.n = n = self.nb * npb
        self.bogie_of = np.repeat(np.arange(self.nb), npb)
        self.x = np.tile(xk, self.nb)  # axle from its bogie centre
        per = lambda name: np.broadcast_to(f(name), (n,)).astype(float)  # noqa: E731
        self.nq = nq = 3 + 2 * self.nb + 2 * n
        self.iyb = 3 + np.arange(self.nb)
        self.ipb = 3 + self.nb + np.arange(self.nb)
        self.iyw = 3 + 2 * self.nb + np.arange(n)
        self.ipw = 3 + 2 * self.nb + n + np.arange(n)

        mc, mb, mw = float(f("body_mass")), float(f("bogie_mass")), float(f("wheelset_mass"))
        self.mw = mw
        hc, hs = float(f("body_cg_height")), float(f("secondary_height"))
        self.Minv = 1.0 / np.concatenate([[mc, float(f("body_roll_inertia")), float(f("body_yaw_inertia"))],
                                          np.full(self.nb, mb), np.full(self.nb, float(f("bogie_yaw_inertia"))),
                                          np.full(n, mw), np.full(n, float(f("wheelset_yaw_inertia")))])
        # suspension: K, C = sum over elements of k g g^T (g the deflection row)
        K, C = np.zeros((nq, nq)), np.zeros((nq, nq))

        def add(g, k, c):
            K[:] += k * np.outer(g, g)
            C[:] += c * np.outer(g, g)

        ksy, csy = float(f("secondary_lateral_stiffness")), float(f("secondary_lateral_damping"))
        bs = float(f("secondary_half_spacing"))
        for j in range(self.nb):
            g = np.zeros(nq)
            g[0], g[2], g[1], g[self.iyb[j]] = 1.0, lb[j], -(hc - hs), -1.0  # ds_j
            add(g, 2 * ksy, 2 * csy)
            g = np.zeros(nq)
            g[self.ipb[j]], g[2] = 1.0, -1.0  # th_j
            add(g, float(f("secondary_yaw_stiffness")), 0.0)
            # the body's roll on the secondary vertical springs (two sides at +-b_s) and the anti-roll bar
            K[1, 1] += 2 * float(f("secondary_vertical_stiffness")) * bs**2 + float(f("anti_roll_stiffness"))
            C[1, 1] += 2 * float(f("secondary_vertical_damping")) * bs**2
        K[1, 1] -= mc * G_ACC * (hc - hs)  # the body's overturning effect over the secondary springs
        kpy, cpy, kpx, cpx, d = (per(s) for s in ("primary_lateral_stiffness", "primary_lateral_damping",
                                                  "primary_longitudinal_stiffness", "primary_longitudinal_damping",
                                                  "primary_half_spacing"))
        for i in range(n):
            j = self.bogie_of[i]
            g = np.zeros(nq)
            g[self.iyw[i]], g[self.iyb[j]], g[self.ipb[j]] = 1.0, -1.0, -self.x[i]  # dp_i
            add(g, 2 * kpy[i], 2 * cpy[i])
            g = np.zeros(nq)
            g[self.ipw[i]], g[self.ipb[j]] = 1.0, -1.0  # dpsi_i
            add(g, 2 * kpx[i] * d[i] ** 2, 2 * cpx[i] * d[i] ** 2)
        self.K, self.C = K, C
        # yaw dampers: generalized force B F, dF/dT = Gd Q' - F / tau
        cyd, kyd = float(f("yaw_damper_rate")), float(f("yaw_damper_stiffness"))
        byd = float(f("yaw_damper_half_spacing"))
        self.B = np.zeros((nq, self.nb))
        self.Gd = np.zeros((self.nb, nq))
        for j in range(self.nb):
            self.B[self.ipb[j], j], self.B[2, j] = -2 * byd, 2 * byd
            if cyd > 0:
                self.Gd[j, self.ipb[j]], self.Gd[j, 2] = kyd * byd, -kyd * byd
        self.relax = kyd / cyd if cyd > 0 else 1.0e3

        # wheelset: primary vertical suspension, loads, contact data
        self.kpz, self.cpz, self.bz = per("primary_vertical_stiffness"), per("primary_vertical_damping"), \
            per("primary_vertical_half_spacing")
        self.Q0 = G_ACC * (mc + self.nb * mb + n * mw) / (2 * n)
        self.Fp = self.Q0 - mw * G_ACC / 2
        self.r, self.b = float(f("rolling_radius")), float(f("contact_half_distance"))
        self.g0, self.rho, self.rs = float(f("gamma0")), float(f("rho0")), float(f("rho0_wheel"))
        self.E, self.nu, self.mu = float(f("young_modulus")), float(f("poisson")), float(f("friction"))
        self.kf = float(flange_stiffness)
        self.sf = float(f("half_clearance")) if flange_clearance is None else float(flange_clearance)
        self.sig = 1 / self.r + 1 / self.rho - 1 / self.rs  # curvature sum of the centred contact
        self.Gmod = self.E / (2 * (1 + self.nu))
        self.c11, self.c22 = float(c11), float(c22)
        self.wheelset_linearization = self._linear_wheelsets() if wheelsets is None else wheelsets
        self._assemble(*self.wheelset_linearization)

    # -- contact geometry of the circular profiles, vectorized over wheelsets ----------------------------------------
    def geometry(self, y):
        """At shifts ``y`` (n,) [m] (positive left): height, roll and their slopes (n,), and per wheel (n, 2),
        column 0 right: contact angle, rolling radius, lateral arm of the contact point (horizontal, track frame)."""
        s0, c0, b, r, rs, rho = np.sin(self.g0), np.cos(self.g0), self.b, self.r, self.rs, self.rho
        side = np.array([-1.0, 1.0])  # column 0 right, 1 left (y positive to the left)
        o0, o1 = side * (b + rs * s0), -(rs * c0 + r)  # wheel-tread centres in the wheelset frame
        R0, R1 = side * (b + rho * s0), -rho * c0  # rail-head centres
        d2 = (rs - rho) ** 2
        y = np.asarray(y, dtype=float)
        z = np.zeros_like(y)
        th = np.tan(self.g0) * y / (b - r * np.tan(self.g0))
        for _ in range(4):  # quadratic convergence: machine precision from this start
            c, s = np.cos(th)[:, None], np.sin(th)[:, None]
            D0 = y[:, None] + c * o0 - s * o1 - R0
            D1 = r + z[:, None] + s * o0 + c * o1 - R1
            res = D0**2 + D1**2 - d2
            Jz = 2 * D1
            Jt = 2 * (D0 * (-s * o0 - c * o1) + D1 * (c * o0 - s * o1))
            det = Jz[:, 0] * Jt[:, 1] - Jt[:, 0] * Jz[:, 1]
            z = z - (res[:, 0] * Jt[:, 1] - Jt[:, 0] * res[:, 1]) / det
            th = th - (Jz[:, 0] * res[:, 1] - res[:, 0] * Jz[:, 1]) / det
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        D0 = y[:, None] + c * o0 - s * o1 - R0
        D1 = r + z[:, None] + s * o0 + c * o1 - R1
        Jz = 2 * D1
        Jt = 2 * (D0 * (-s * o0 - c * o1) + D1 * (c * o0 - s * o1))
        Jy = 2 * D0
        det = Jz[:, 0] * Jt[:, 1] - Jt[:, 0] * Jz[:, 1]
        dz = -(Jy[:, 0] * Jt[:, 1] - Jt[:, 0] * Jy[:, 1]) / det
        dth = -(Jz[:, 0] * Jy[:, 1] - Jy[:, 0] * Jz[:, 1]) / det
        e0, e1 = -D0 / (rs - rho), -D1 / (rs - rho)  # unit vector from the tread centre to the rail-head centre
        # contact point relative to the wheelset centre: (tread centre - wheelset centre) + rs e
        p0, p1 = c * o0 - s * o1 + rs * e0, s * o0 + c * o1 + rs * e1
        gam = np.arctan2(-side * e0, e1)
        rad = p0 * s - p1 * c  # distance from the rolled axle
        arm = side * p0  # horizontal distance across the track
        return z, th, dz, dth, gam, rad, arm

    # -- creep (Chartet on a circular Hertz patch) --------------------------------------------------------------------
    def creep(self, nx, ny, N):
        """Creep forces ``Tx, Ty`` and ``dTx/dnu_x`` at creepages ``nx, ny`` and normal force ``N`` (n, 2) [N]."""
        pos = N > 0
        Ns = np.where(pos, N, 1.0)
        a = (3 * Ns * (1 - self.nu**2) / (self.E * self.sig)) ** (1 / 3)
        fx, fy = self.Gmod * a * a * self.c11, self.Gmod * a * a * self.c22
        tx, ty = fx * nx, fy * ny
        L = self.mu * Ns
        S = np.sqrt(1 + (tx * tx + ty * ty) / (L * L))
        dtx = fx / S - tx * tx * fx / (L * L * S**3)
        return np.where(pos, tx / S, 0.0), np.where(pos, ty / S, 0.0), np.where(pos, dtx, 0.0)

    @staticmethod
    def _normal(load, Mx_s, Ty, gam, rad, arm):
        """Normal forces (n, 2) from the wheelset's vertical and roll equilibrium; the creep forces' vertical
        resultant and roll moment."""
        sg, cg = np.sin(gam), np.cos(gam)
        FzT = Ty[:, 0] * sg[:, 0] - Ty[:, 1] * sg[:, 1]
        MxT = Ty[:, 0] * (arm[:, 0] * sg[:, 0] + rad[:, 0] * cg[:, 0]) + Ty[:, 1] * (arm[:, 1] * sg[:, 1]
                                                                                  + rad[:, 1] * cg[:, 1])
        tot, mom = load + FzT, -(Mx_s + MxT)
        a11, a12 = cg[:, 0], cg[:, 1]
        a21 = rad[:, 0] * sg[:, 0] - arm[:, 0] * cg[:, 0]
        a22 = arm[:, 1] * cg[:, 1] - rad[:, 1] * sg[:, 1]
        det = a11 * a22 - a12 * a21
        return np.stack([(tot * a22 - a12 * mom) / det, (a11 * mom - a21 * tot) / det], axis=-1), FzT, MxT

    def wheelset_forces(self, yw, pw, ywd, pwd, V):
        """Generalized forces on ``y_w`` and ``psi_w`` (n,) each [N, N m] of everything local to the wheelsets:
        the constraint (primary vertical springs and dampers with preload, wheelset gravity), the flange spring,
        the creep forces and the normal forces' creep coupling."""
        y = -yw
        z, th, dz, dth, gam, rad, arm = self.geometry(y)
        w, phi, dw, dphi = -z, th, dz, -dth  # dw/dy_w, dphi/dy_w
        wd, phid = dw * ywd, dphi * ywd
        sgn = np.array([1.0, -1.0])  # right, left
        e = -w[:, None] - sgn * (self.bz * phi)[:, None]
        ed = -wd[:, None] - sgn * (self.bz * phid)[:, None]
        Fs = self.kpz[:, None] * e + self.cpz[:, None] * ed + self.Fp  # per axle box, compression positive
        Uw = -Fs.sum(axis=1) - self.mw * G_ACC
        Uphi = -self.bz * (Fs[:, 0] - Fs[:, 1])
        gap = np.maximum(np.abs(y) - self.sf, 0.0)
        Uy = -self.kf * gap * np.sign(y)  # dU_flange / dy_w
        Fy = -(Uw * dw + Uphi * dphi + Uy)
        # creep
        cg, sg = np.cos(gam), np.sin(gam)
        u_y = ywd[:, None] - rad * phid[:, None] - V * pw[:, None]
        u_z = wd[:, None] + sgn * arm * phid[:, None]
        nu_y = (u_y * cg - u_z * sgn * sg) / V
        nu_x0 = -(rad - self.r) / self.r - sgn * self.b * pwd[:, None] / V
        load, Mx_s = self.mw * G_ACC + Fs.sum(axis=1), self.bz * (Fs[:, 0] - Fs[:, 1])
        N0, _, _ = self._normal(load, Mx_s, np.zeros_like(nu_y), gam, rad, arm)
        tx0, ty0, dtx = self.creep(nu_x0, nu_y, N0)
        den = dtx.sum(axis=1)
        nu_x = nu_x0 - (tx0.sum(axis=1) / np.where(den > 1e-9, den, 1.0))[:, None]
        N1, _, _ = self._normal(load, Mx_s, ty0, gam, rad, arm)
        Tx, Ty, _ = self.creep(nu_x, nu_y, N1)
        _, FzT, MxT = self._normal(load, Mx_s, Ty, gam, rad, arm)
        FyT = -(Ty[:, 0] * cg[:, 0] + Ty[:, 1] * cg[:, 1])
        Fy = Fy + FyT + FzT * dw + MxT * dphi
        Mz = arm[:, 0] * Tx[:, 0] - arm[:, 1] * Tx[:, 1]
        return Fy, Mz

    # -- the nonlinear vector field -----------------------------------------------------------------------------------
    def rhs(self, t, x, V):
        """``dx/dT`` of the state ``(Q, Q', F)`` at speed ``V`` [m/s] (signature of ``solve_ivp`` with
        ``args=(V,)``)."""
        nq = self.nq
        Q, Qd, F = x[:nq], x[nq:2 * nq], x[2 * nq:]
        Fy, Mz = self.wheelset_forces(Q[self.iyw], Q[self.ipw], Qd[self.iyw], Qd[self.ipw], V)
        gen = -self.K @ Q - self.C @ Qd + self.B @ F
        gen[self.iyw] += Fy
        gen[self.ipw] += Mz
        return np.concatenate([Qd, self.Minv * gen, self.Gd @ Qd - self.relax * F])

    # -- linearization ------------------------------------------------------------------------------------------------
    def _linear_wheelsets(self, h=1.0e-6, speeds=(10.0, 100.0)):
        """``(Kw, Cw0, Cw1)``: per wheelset the 2x2 stiffness ``Kw`` (-d force / d(y_w, psi_w)) and damping
        ``Cw0 + Cw1 / V`` of :meth:`wheelset_forces` at the centred state, by central differences (steps ``h``
        and ``2 h`` in m, rad, m/s, rad/s, Richardson-extrapolated)."""
        z = np.zeros(self.n)

        def central(k, V, step):
            args = [z, z, z, z]
            args[k] = z + step
            fp = self.wheelset_forces(*args, V)
            args[k] = z - step
            fm = self.wheelset_forces(*args, V)
            return -np.stack([fp[0] - fm[0], fp[1] - fm[1]], axis=-1) / (2 * step)  # (n, 2)

        def jac(k, V):  # Richardson's extrapolation of steps h and 2h: error O(h^4) (the creep law's saturation)
            return (4 * central(k, V, h) - central(k, V, 2 * h)) / 3

        Kw = np.stack([jac(0, speeds[0]), jac(1, speeds[0])], axis=-1)  # (n, force, coordinate)
        D = [np.stack([jac(2, V), jac(3, V)], axis=-1) for V in speeds]
        Cw1 = (D[0] - D[1]) / (1 / speeds[0] - 1 / speeds[1])
        return Kw, D[0] - Cw1 / speeds[0], Cw1

    def _assemble(self, Kw, Cw0, Cw1):
        """Stiffness ``K + Kw`` and damping ``C + Cw0``, ``Cw1`` (the part in ``1/V``) of the whole vehicle."""
        self._Kfull = self.K.copy()
        self._C0, self._C1 = self.C.copy(), np.zeros_like(self.C)
        for i in range(self.n):
            idx = np.array([self.iyw[i], self.ipw[i]])
            self._Kfull[np.ix_(idx, idx)] += Kw[i]
            self._C0[np.ix_(idx, idx)] += Cw0[i]
            self._C1[np.ix_(idx, idx)] += Cw1[i]

    def state_matrix(self, V):
        """The state matrix ``d rhs / dx`` at the centred state at speed ``V`` [m/s], ``(2 nq + nb)`` square."""
        nq, nb = self.nq, self.nb
        A = np.zeros((2 * nq + nb, 2 * nq + nb))
        A[:nq, nq:2 * nq] = np.eye(nq)
        A[nq:2 * nq, :nq] = -self.Minv[:, None] * self._Kfull
        A[nq:2 * nq, nq:2 * nq] = -self.Minv[:, None] * (self._C0 + self._C1 / V)
        A[nq:2 * nq, 2 * nq:] = self.Minv[:, None] * self.B
        A[2 * nq:, nq:2 * nq] = self.Gd
        A[2 * nq:, 2 * nq:] = -self.relax * np.eye(nb)
        return A

    def growth(self, V):
        """``max Re lambda`` of :meth:`state_matrix` [1/s]."""
        return float(np.max(np.linalg.eigvals(self.state_matrix(V)).real))

    def critical_speed(self, speeds, xtol=1e-10, rtol=1e-13):
        """Lowest speed of the grid ``speeds`` (increasing) bracket at which ``max Re lambda`` turns positive,
        refined by ``brentq``: ``0`` if unstable at ``speeds[0]``, ``inf`` if stable on the whole grid."""
        g_prev = self.growth(speeds[0])
        if g_prev > 0:
            return 0.0
        for lo, hi in zip(speeds[:-1], speeds[1:]):
            g = self.growth(hi)
            if g > 0:
                return brentq(self.growth, lo, hi, xtol=xtol, rtol=rtol)
        return float("inf")
