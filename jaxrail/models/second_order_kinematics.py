"""Kinematics and kinetic energy of the second-order model (report chapter 3, sections 31-35, and 44).

Positions and orientations of the body and of the rigidly guided wheelsets as functions of the coordinates
``q = (s, v, phi, psi, w, chi, chi_1..chi_n)`` and of the contact-constrained wheelset heave ``w_i`` and roll
``phi_i``; the kinetic energy ``T`` (44,1), (44,3) is formed from them, and :mod:`jaxrail.models.second_order`
lets JAX differentiate it. Report frame: ``x`` forward, ``y`` right, ``z`` down (docs/theory.md §0).

- Body rotation (31, checked against (42,2) and (44,2)): ``R_b = R_x(phi) R_y(chi) R_z(psi)`` (yaw, then pitch,
  then roll, in fixed axes). This order is the one that reproduces the report's second-order terms: the gravity
  displacement ``s_go = w - a_o chi + a_o phi psi + h (phi^2 + chi^2)/2`` (42,2) and the longitudinal velocity
  ``s' - h chi' - a_o (chi chi' + psi psi')`` of the body's centre of mass in (44,2).
- Wheelset centre (glissieres, 32): on the body's vertical line through ``(a_i, 0, zeta_i)`` (body coordinates),
  at the height ``w_i`` given by the contact; so ``x_i = s + a_i R_xx + zeta_i R_xz`` exactly, which gives the
  terms ``a_i s' (chi chi' - psi psi') - s' chi' (w - w_i) - chi s' (w' - w_i')`` of (44,4). The lateral position
  is ``v_i = v + a_i psi`` (32,7b), the argument of the contact geometry; its second-order glissiere terms
  (``a_i phi chi - phi zeta_i``) enter ``T`` and ``U`` only at third order and are dropped, as in (44,4).
- Wheelset rotation ``R_i = R_z(psi) R_x(phi_i) R_y(theta_i)`` with the rolling angle ``theta_i = -(s/r - chi_i)``
  (rolling forward is a negative rotation about ``y``): angular velocity in the wheelset's non-spinning axes
  ``(phi_i', -(s'/r - chi_i') + psi' sin(phi_i), psi' cos(phi_i))``. Its spin term
  ``I_yi/2 (s'/r - chi_i' - psi' sin phi_i)^2`` carries ``-I_yi (s'/r) psi' phi_i`` (44,4), whence the gyroscopic
  couplings ``-I_yi (s'/r) phi_i'`` (yaw) and ``+I_yi (s'/r) psi'`` (wheelset roll) of the remark after (45,1).

``T`` is written as ``u . K u / 2`` with ``K`` constant (:func:`weighted`) and velocity components ``u`` linear in
``q'`` (:func:`velocities`): ``u = (dp/dT, omega)`` with ``p(q)`` the positions of the centres of mass and the
wheelset rolls (:func:`positions`) and ``omega`` the body's angular velocity in body axes and the wheelset yaw and
spin rates (:func:`rotation_rates`). With ``u = A(q) q'``, Lagrange's equations of ``T`` are (Kane's form, used by
:class:`jaxrail.SecondOrderModel`)::

    d/dT dT/dq' - dT/dq = A^T K A q'' + A^T K A' q' + A_w'^T K_w omega - (d omega/dq)^T K_w omega

with ``A' = dA/dT``; for the position rates ``d/dq (dp/dT) = A_p'`` (symmetric second derivatives), so only the
``omega`` part keeps the last two terms, and ``A_p' q' = d^2 p(q + e q')/de^2`` is one second-order ``jax.jvp``.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..core._custom_types import Array

__all__ = ["body_rotation", "positions", "rotation_rates", "velocities", "weighted", "kinetic_energy", "kane_terms"]


def _rx(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.array([[o, z, z], [z, c, -s], [z, s, c]])


def _ry(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.array([[c, z, s], [z, o, z], [-s, z, c]])


def _rz(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.array([[c, -s, z], [s, c, z], [z, z, o]])


def body_rotation(phi, chi, psi) -> Array:
    """``R_b = R_x(phi) R_y(chi) R_z(psi)``: body axes to track axes (exact; see the module docstring)."""
    return _rx(phi) @ _ry(chi) @ _rz(psi)


def _positions(veh, q, w_i):
    """Body centre of mass (3,) and wheelset centres (n, 3) in the track frame [m] (columns 0 and 2 of ``R_b``
    written out: ``R_b[:, 0] = (c_chi c_psi, c_phi s_psi + s_phi s_chi c_psi, s_phi s_psi - c_phi s_chi c_psi)``,
    ``R_b[:, 2] = (s_chi, -s_phi c_chi, c_phi c_chi)``)."""
    s, v, phi, psi, w, chi = q[0], q[1], q[2], q[3], q[4], q[5]
    cf, sf, cc, sc, cp, sp = jnp.cos(phi), jnp.sin(phi), jnp.cos(chi), jnp.sin(chi), jnp.cos(psi), jnp.sin(psi)
    r00, r10, r20 = cc * cp, cf * sp + sf * sc * cp, sf * sp - cf * sc * cp
    r02, r12, r22 = sc, -sf * cc, cf * cc
    ao, h = veh.body_cg_offset, veh.cg_height
    cg = jnp.stack([s + r00 * ao - r02 * h, v + r10 * ao - r12 * h, w + r20 * ao - r22 * h])
    a = veh.axle_positions
    zeta = (w_i - w - a * r20) / r22  # glissiere: the axle centre's height is w_i
    centres = jnp.stack([s + a * r00 + zeta * r02, v + a * psi, w_i], axis=-1)
    return cg, centres


def positions(veh, q, w_i, phi_i) -> Array:
    """``p`` (3 + 4n,): body centre of mass (3), wheelset centres (n x 3, row-major) [m] and wheelset rolls
    ``phi_i`` (n) [rad]; their rates are the first part of :func:`velocities`."""
    cg, centres = _positions(veh, q, w_i)
    return jnp.concatenate([cg, centres.reshape(-1), phi_i])


def rotation_rates(veh, q, qd, phi_i, gyroscopic: bool = True) -> Array:
    """``omega`` (3 + 2n,): the body's angular velocity in body axes (3) [rad/s] (``R_b^T R_b'`` of
    ``R_x(phi) R_y(chi) R_z(psi)``: ``(phi' c_chi c_psi + chi' s_psi, chi' c_psi - phi' c_chi s_psi,
    phi' s_chi + psi')``), the wheelset yaw rates ``psi' cos phi_i`` and spin rates ``s'/r - chi_i' - psi' sin phi_i``
    (without ``- psi' sin phi_i`` when ``gyroscopic=False``)."""
    sd, phid, psid, chid = qd[0], qd[2], qd[3], qd[5]
    cc, sc, cp, sp = jnp.cos(q[5]), jnp.sin(q[5]), jnp.cos(q[3]), jnp.sin(q[3])
    om = jnp.stack([phid * cc * cp + chid * sp, chid * cp - phid * cc * sp, phid * sc + psid])
    n = veh.axle_positions.shape[0]
    spin = sd / veh.rolling_radius - qd[6:6 + n]  # rolling rate s'/r - chi_i' (44,4)
    if gyroscopic:
        spin = spin - psid * jnp.sin(phi_i)
    return jnp.concatenate([om, psid * jnp.cos(phi_i), spin])


def velocities(veh, q, qd, w_i, phi_i, wd_i, phid_i, gyroscopic: bool = True) -> Array:
    """The velocity components ``u = (dp/dT, omega)`` (6 + 6n,) of :func:`kinetic_energy`, linear in the rates
    (:func:`positions`, :func:`rotation_rates`): centre-of-mass velocities [m/s], wheelset roll rates, body angular
    velocity, wheelset yaw and spin rates [rad/s]."""
    p_d = jax.jvp(lambda qq, ww, pp: positions(veh, qq, ww, pp), (q, w_i, phi_i), (qd, wd_i, phid_i))[1]
    return jnp.concatenate([p_d, rotation_rates(veh, q, qd, phi_i, gyroscopic)])


def weighted(veh, u) -> Array:
    """``K u`` for the velocity components of :func:`velocities` (or their position part ``dp/dT`` alone): body
    mass, wheelset masses and roll inertias, the body inertia tensor with the roll-yaw product ``I_xzo``, wheelset
    yaw and spin inertias, so that ``T = u . K u / 2``."""
    n = veh.axle_positions.shape[0]
    ws = lambda x: jnp.broadcast_to(x, (n,))  # noqa: E731
    k = jnp.concatenate([jnp.broadcast_to(veh.body_mass, (3,)), jnp.repeat(ws(veh.wheelset_mass), 3),
                         ws(veh.wheelset_roll_inertia),
                         jnp.stack([veh.body_roll_inertia, veh.body_pitch_inertia, veh.body_yaw_inertia]),
                         ws(veh.wheelset_yaw_inertia), ws(veh.wheelset_spin_inertia)])
    m = u.shape[-1]
    Ku = k[:m] * u
    if m == k.shape[0]:  # the roll-yaw product of the body (44,1)
        i, Ixz = 3 + 4 * n, veh.body_roll_yaw_product
        Ku = Ku.at[i].add(-Ixz * u[i + 2]).at[i + 2].add(-Ixz * u[i])
    return Ku


def kinetic_energy(veh, q, qd, w_i, phi_i, wd_i, phid_i, gyroscopic: bool = True) -> Array:
    """Kinetic energy ``T`` [J] of body and wheelsets, (44,1) + (44,3) summed as (44,6), from exact rotations.

    ``q, qd`` (6 + n,) coordinates and their rates; ``w_i, phi_i`` (n,) wheelset heave [m] and roll [rad] from the
    contact geometry, ``wd_i, phid_i`` their rates (the caller obtains them by ``jax.jvp`` of the constraint, so
    that ``T`` stays a function of ``(q, qd)`` alone). ``gyroscopic=False`` drops the spin's coupling to yaw
    (``psi' sin phi_i`` in the spin rate): the report's first-order field without gyroscopic terms.
    ``T = u . K u / 2`` with :func:`velocities` and :func:`weighted`.
    """
    u = velocities(veh, q, qd, w_i, phi_i, wd_i, phid_i, gyroscopic)
    return 0.5 * jnp.dot(u, weighted(veh, u))


def kane_terms(veh, pos, omega, x: Array, xd: Array, xq: Array, A_p: Array, flexible: bool):
    """``M`` and the velocity terms ``h`` of ``d/dT dT/dq' - dT/dq = M q'' + h`` (Kane's form, module docstring).

    ``pos(x)`` the positions of :func:`positions` and ``omega(x, rate)`` the rotation rates of
    :func:`rotation_rates` as functions of the extended coordinates ``x = (q, d)`` (``d`` the massless track
    deflections of a flexible track, else ``x = q``) moving at ``x' = xd``; ``xq`` the rate ``(q', 0)`` (the rates
    that enter ``T``), ``A_p`` the ``q``-rows of the position rates ``dp/dT``.

    ``T`` depends on ``d`` but not on ``d'``: the time derivative of ``dT/dq'`` takes the ``d'`` terms, and the
    position part gains ``(d2 p/dq_k dd . d')^T K u_p``, which the symmetry of second derivatives cancels on a rigid
    track (``flexible=False``).
    """
    nq, nx = A_p.shape[0], x.shape[0]
    qd = xd[:nq]
    acc_p = jax.jvp(lambda xx: jax.jvp(pos, (xx,), (xq,))[1], (x,), (xd,))[1]  # d/dT (A_p) q'
    u_p = qd @ A_p
    eye_q, eye_x = jnp.eye(nq, dtype=x.dtype), jnp.eye(nx, dtype=x.dtype)
    O, dO = jax.vmap(lambda a, b: jax.jvp(lambda xx: omega(xx, a), (x,), (b,)))(
        jnp.concatenate([eye_q, jnp.broadcast_to(qd, (nq, nq))]),
        jnp.concatenate([jnp.broadcast_to(xd, (nq, nx)), eye_x[:nq]]))
    A_w, A_w_dot, D_w, u_w = O[:nq], dO[:nq], dO[nq:], O[nq]  # u_w = omega(x, q'), D_w[k] = d omega/dq_k
    A = jnp.concatenate([A_p, A_w], axis=1)
    KA = jax.vmap(lambda r: weighted(veh, r))(A)
    Ku = weighted(veh, jnp.concatenate([u_p, u_w]))
    Ku_p, Ku_w = Ku[:A_p.shape[1]], Ku[A_p.shape[1]:]
    M = A @ KA.T
    h = KA @ jnp.concatenate([acc_p, qd @ A_w_dot]) + A_w_dot @ Ku_w - D_w @ Ku_w
    if flexible:
        xdd = jnp.concatenate([jnp.zeros(nq, dtype=x.dtype), xd[nq:]])
        extra = jax.vmap(lambda e: jax.jvp(lambda xx: jax.jvp(pos, (xx,), (e,))[1], (x,), (xdd,))[1])(eye_x[:nq])
        h = h + extra @ Ku_p
    return M, h
