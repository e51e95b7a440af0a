"""An independent NumPy right-hand side of the first-order model (52,8) for the scipy baseline of bench_ensemble.

Same equations as :mod:`jaxrail.models.first_order` (see its docstring), written out by hand without autodiff:
closed-form circular geometry (Newton with the analytic Jacobian, slopes by the implicit-function theorem),
analytic gradient of the potential energy and of the Rayleigh function, Chartet's law (46,19) with a circular
Hertz patch and Kalker's C11/C22 of a circle, the quasi-static normal forces and free-rolling correction. Scope: a
perfect rigid track, no gyroscopic terms, no spin creepage (the defaults of ``jr.FirstOrderModel``).
"""

from __future__ import annotations

import numpy as np

G_ACC = 9.81


class NumpyFirstOrder:
    def __init__(self, veh, c11, c22, flange_stiffness=2.0e7, flange_clearance=None):
        f = lambda x: np.asarray(x, dtype=float)  # noqa: E731
        self.a = f(veh.axle_positions)
        self.n = self.a.size
        self.mo, self.mi = float(veh.body_mass), f(veh.wheelset_mass)
        self.h, self.ao = float(veh.cg_height), float(veh.body_cg_offset)
        self.ci, self.ki, self.bi = f(veh.spring_rate), f(veh.damper_rate), f(veh.suspension_half_track)
        self.b, self.r = float(veh.contact_half_distance), float(veh.rolling_radius)
        self.g0, self.rho, self.rs = float(veh.gamma0), float(veh.rho0), float(veh.rho0_wheel)
        self.E, self.nu, self.mu = float(veh.young_modulus), float(veh.poisson), float(veh.friction)
        self.Q0 = f(veh.wheel_loads)
        self.kf = flange_stiffness
        self.sf = float(veh.half_clearance) if flange_clearance is None else flange_clearance
        self.Go, self.Gi = G_ACC * self.mo, G_ACC * self.mi
        self.pre = 2 * self.Q0 - self.Gi
        m = self.mo + self.mi.sum()
        Ix = float(veh.body_roll_inertia) + self.mo * self.h**2
        Ixz = float(veh.body_roll_yaw_product) - self.mo * self.ao * self.h
        Iz = (float(veh.body_yaw_inertia) + self.mo * self.ao**2 + f(veh.wheelset_yaw_inertia).sum()
              + (self.mi * self.a**2).sum())
        Iy = float(veh.body_pitch_inertia) + self.mo * (self.ao**2 + self.h**2)
        Iys = Iy - (self.mo * self.h) ** 2 / (m + f(veh.wheelset_spin_inertia).sum() / self.r**2)
        M = np.zeros((5, 5))
        M[0, 0], M[0, 1], M[1, 0], M[1, 1] = m, self.mo * self.h, self.mo * self.h, Ix
        M[1, 2] = M[2, 1] = -Ixz
        M[2, 2], M[3, 3], M[4, 4] = Iz, self.mo, Iys
        self.Minv = np.linalg.inv(M)
        # patch and creep constants (circular Hertz contact, central curvature sum)
        self.sig = 1 / self.r + 1 / self.rho - 1 / self.rs
        self.Gmod = self.E / (2 * (1 + self.nu))
        self.c11, self.c22 = c11, c22
        s0, c0 = np.sin(self.g0), np.cos(self.g0)
        self.o = {1: np.array([self.b + self.rs * s0, -self.rs * c0 - self.r]),
                  -1: np.array([-(self.b + self.rs * s0), -self.rs * c0 - self.r])}
        self.Rc = {1: np.array([self.b + self.rho * s0, -self.rho * c0]),
                   -1: np.array([-(self.b + self.rho * s0), -self.rho * c0])}
        self.d2 = (self.rs - self.rho) ** 2

    # geometry -----------------------------------------------------------------------------------------------------
    def geometry(self, y):
        """(height, roll, gamma_L, gamma_R, r_L, r_R, arm_L, arm_R) and d(height)/dy, d(roll)/dy."""
        tg = np.tan(self.g0)
        z, th = 0.0, tg * y / (self.b - self.r * tg)
        for _ in range(6):
            c, s = np.cos(th), np.sin(th)
            O = np.array([y, self.r + z])
            res, J, dres_dy = np.zeros(2), np.zeros((2, 2)), np.zeros(2)
            for k, side in enumerate((1, -1)):
                o = self.o[side]
                W = O + np.array([c * o[0] - s * o[1], s * o[0] + c * o[1]])
                D = W - self.Rc[side]
                res[k] = D @ D - self.d2
                dW = np.array([-s * o[0] - c * o[1], c * o[0] - s * o[1]])
                J[k] = [2 * D[1], 2 * D @ dW]
                dres_dy[k] = 2 * D[0]
            z, th = np.array([z, th]) - np.linalg.solve(J, res)
        dz, dth = -np.linalg.solve(J, dres_dy)
        c, s = np.cos(th), np.sin(th)
        O = np.array([y, self.r + z])
        dax = np.array([c, s])
        out = []
        for side in (1, -1):
            o = self.o[side]
            W = O + np.array([c * o[0] - s * o[1], s * o[0] + c * o[1]])
            e = (self.Rc[side] - W) / (self.rs - self.rho)
            P = W + self.rs * e
            gam = np.arctan2(-side * e[0], e[1])
            rel = P - O
            # rolling radius: distance from the rolled axle; arm: horizontal distance across the track
            out.append((gam, rel[0] * dax[1] - rel[1] * dax[0], side * rel[0]))
        (gL, rL, aL), (gR, rR, aR) = out
        return np.array([z, th, gL, gR, rL, rR, aL, aR]), dz, dth

    # creep (Chartet, circular patch) --------------------------------------------------------------------------------
    def creep(self, nx, ny, N):
        pos = N > 0
        Ns = np.where(pos, N, 1.0)
        a = (3 * Ns * (1 - self.nu**2) / (self.E * self.sig)) ** (1 / 3)
        fx, fy = self.Gmod * a * a * self.c11, self.Gmod * a * a * self.c22
        tx, ty = fx * nx, fy * ny
        L = self.mu * Ns
        S = np.sqrt(1 + (tx * tx + ty * ty) / (L * L))
        Tx, Ty = np.where(pos, tx / S, 0.0), np.where(pos, ty / S, 0.0)
        dTx = np.where(pos, fx / S - tx * tx * fx / (L * L * S**3), 0.0)
        return Tx, Ty, dTx

    # vector field ------------------------------------------------------------------------------------------------
    def rhs(self, t, x, V):
        a, n = self.a, self.n
        q, qd = x[:5], x[5:10]
        v, phi, psi, w, chi = q
        vd, phid, psid, wd, chid = qd
        geo = np.zeros((n, 8))
        dh, dr = np.zeros(n), np.zeros(n)
        y = -(v + a * psi)
        for i in range(n):
            geo[i], dh[i], dr[i] = self.geometry(y[i])
        yd = -(vd + a * psid)
        w_i, phi_i = -geo[:, 0], geo[:, 1]
        wd_i, phid_i = -dh * yd, dr * yd
        sgn = np.array([1.0, -1.0])
        base = w - a * chi - w_i
        e = base[:, None] + sgn * (self.bi * (phi - phi_i))[:, None]
        ed = (wd - a * chid - wd_i)[:, None] + sgn * (self.bi * (phid - phid_i))[:, None]
        fd = 0.5 * self.ki[:, None] * ed
        F = 0.5 * self.ci[:, None] * e + 0.5 * self.pre[:, None]
        # gradient of U and of the Rayleigh function (the dampers), chained through w_i(v_i), phi_i(v_i), y_i(v_i)
        Fs = F + fd
        grad = np.zeros(5)
        grad[1] = np.sum(self.bi * (Fs[:, 0] - Fs[:, 1])) - self.Go * self.h * phi - self.Go * self.ao * psi
        grad[2] = -self.Go * self.ao * phi
        grad[3] = Fs.sum() - self.Go
        grad[4] = -np.sum(a * Fs.sum(axis=1)) + self.Go * self.ao - self.Go * self.h * chi
        gap = np.maximum(np.abs(y) - self.sf, 0.0)
        Uy = self.kf * gap * np.sign(y)
        Uw = -Fs.sum(axis=1) - self.Gi
        Uphi = -self.bi * (Fs[:, 0] - Fs[:, 1])
        dw_dv, dphi_dv = dh, -dr
        per = Uw * dw_dv + Uphi * dphi_dv - Uy
        grad[0] += per.sum()
        grad[2] += np.sum(a * per)
        # contact
        Fz_s = Fs.sum(axis=1)
        Mx_s = self.bi * (Fs[:, 0] - Fs[:, 1])
        gam = np.stack([geo[:, 3], geo[:, 2]], axis=-1)
        rad = np.stack([geo[:, 5], geo[:, 4]], axis=-1)
        arm = np.stack([geo[:, 7], geo[:, 6]], axis=-1)
        sg, cg = np.sin(gam), np.cos(gam)
        u_y = (vd + a * psid)[:, None] - rad * phid_i[:, None] - V * psi
        u_z = wd_i[:, None] + sgn * arm * phid_i[:, None]
        nu_y = (u_y * cg - u_z * sgn * sg) / V
        nu_x0 = -(rad - self.r) / self.r - sgn * self.b * psid / V

        def normal(Ty):
            FzT = Ty[:, 0] * sg[:, 0] - Ty[:, 1] * sg[:, 1]
            MxT = (Ty[:, 0] * (arm[:, 0] * sg[:, 0] + rad[:, 0] * cg[:, 0])
                   + Ty[:, 1] * (arm[:, 1] * sg[:, 1] + rad[:, 1] * cg[:, 1]))
            load = self.Gi + Fz_s + FzT
            mom = -(Mx_s + MxT)
            a11, a12 = cg[:, 0], cg[:, 1]
            a21 = rad[:, 0] * sg[:, 0] - arm[:, 0] * cg[:, 0]
            a22 = arm[:, 1] * cg[:, 1] - rad[:, 1] * sg[:, 1]
            det = a11 * a22 - a12 * a21
            return np.stack([(load * a22 - a12 * mom) / det, (a11 * mom - a21 * load) / det], axis=-1), FzT, MxT

        N0, _, _ = normal(np.zeros_like(nu_y))
        tx0, ty0, dtx = self.creep(nu_x0, nu_y, N0)
        den = dtx.sum(axis=1)
        den = np.where(den > 1e-9, den, 1.0)
        nu_x = nu_x0 - (tx0.sum(axis=1) / den)[:, None]
        N1, _, _ = normal(ty0)
        Tx, Ty, _ = self.creep(nu_x, nu_y, N1)
        N, FzT, MxT = normal(Ty)
        FyT = -(Ty[:, 0] * cg[:, 0] + Ty[:, 1] * cg[:, 1])
        Fax = FyT + FzT * dw_dv + MxT * dphi_dv
        Mz = arm[:, 0] * Tx[:, 0] - arm[:, 1] * Tx[:, 1]
        Q = -grad
        Q[0] += Fax.sum()
        Q[2] += np.sum(a * Fax + Mz)
        return np.concatenate([qd, self.Minv @ Q])
