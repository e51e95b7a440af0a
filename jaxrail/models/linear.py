"""Level L0: the linear dimensionless model of de Pater's report, section 54, equations (54,23a/b).

Dimensionless time ``t`` (physical time ``T = (ell/W) t``), dimensionless speed ``V = V_phys / W``; primes are
``d/dt``. The lateral motion of the rigid frame on a straight, perfect, rigid track, coordinates
``q = (v, phi, psi)`` (lateral displacement / ell... see docs/theory.md §2), is (54,23b)::

          v'' + m_vphi phi''              + V^-1 v'  + C v  - psi        = 0
    m_vphi v'' + m_phi  phi''             + k_phi phi' + phi             = 0
                          m_psi psi''     + Gamma V^-1 psi' + Gamma v + Gamma A C psi = 0

i.e. ``M q'' + D(V) q' + K q = 0``. The symmetric (vertical, pitch, spin) motion (54,23a) decouples and is always
stable.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.checks import as_array, require
from ..core._custom_types import Array, ScalarLike

__all__ = [
    "LinearLateral",
    "LinearSymmetric",
    "lateral_matrices",
    "lateral_state_matrix",
    "lateral_eigenvalues",
    "lateral_polynomial",
    "lateral_polynomial_terms",
    "symmetric_matrices",
    "symmetric_eigenvalues",
]


class LinearLateral(eqx.Module):
    """Parameters of the linear lateral model (54,23b); every field is an array leaf (dimensionless).

    Fields:
        C: gravitational stiffness (54,21), ``C = G ell / (K (rho0* - rho0))``; ``C > 0`` for a hollow tread.
        A: yaw counterpart of ``C`` (54,24); ``A = 1 - beta^2/Gamma`` for equal creep coefficients (54,26).
        Gamma: conicity group (54,24), ``Gamma = (gamma0 b / r) rho0*/(rho0* - rho0) > 0``.
        m_psi: yaw inertia group (53,13b), ``I_z g / (G ell^2) > 0``.
        m_phi: roll inertia group (53,13), ``(W/(ell omega_phi))^2 > 0``.
        m_vphi: roll-lateral inertia coupling (53,13); ``m_vphi^2 < m_phi`` (positive definite mass matrix).
        k_phi: roll damping group (53,18), ``>= 0``.

    Validity: the preconditions are checked on concrete values (a ``ValueError`` says what to change); inside
    ``jit``/``vmap`` a bad point gives NaN results instead. ``k_phi = 0`` together with ``m_vphi = 0`` is
    refused: the roll mode is then undamped and decoupled, neutral at every speed, so no loss of stability is
    defined.

    Example:
        >>> import jaxrail as jr
        >>> p = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
        >>> float(jr.critical_speed(p)) > 0
        True
    """

    C: Array = eqx.field(converter=as_array)
    A: Array = eqx.field(converter=as_array)
    Gamma: Array = eqx.field(converter=as_array)
    m_psi: Array = eqx.field(converter=as_array)
    m_phi: Array = eqx.field(converter=as_array)
    m_vphi: Array = eqx.field(converter=as_array)
    k_phi: Array = eqx.field(converter=as_array)

    def __check_init__(self):
        require(self.Gamma > 0, f"LinearLateral: Gamma must be > 0 (conicity group (54,24)), got {self.Gamma}.")
        require(self.m_psi > 0, f"LinearLateral: m_psi must be > 0 (yaw inertia group), got {self.m_psi}.")
        require(self.m_phi > 0, f"LinearLateral: m_phi must be > 0 (roll inertia group), got {self.m_phi}.")
        require(
            self.m_phi > self.m_vphi**2,
            "LinearLateral: the mass matrix must be positive definite, i.e. m_vphi**2 < m_phi; got "
            f"m_vphi={self.m_vphi}, m_phi={self.m_phi}. Lower the roll-lateral coupling or raise m_phi.",
        )
        require(self.k_phi >= 0, f"LinearLateral: k_phi must be >= 0 (roll damping), got {self.k_phi}.")
        require(
            (self.k_phi > 0) | (self.m_vphi != 0),
            "LinearLateral: k_phi = 0 with m_vphi = 0 leaves the roll mode undamped and decoupled (neutral at "
            "every speed), so no critical speed is defined; give k_phi > 0 or a coupling m_vphi != 0.",
        )
        require(
            1 + self.A * self.C**2 > 0,
            "LinearLateral: 1 + A C^2 must be > 0 (det K > 0), otherwise the frame diverges statically; got "
            f"A={self.A}, C={self.C}.",
        )


class LinearSymmetric(eqx.Module):
    """Parameters of the linear symmetric model (54,23a) (dimensionless array leaves).

    ``m_w w'' + k_w w' + w = 0``, ``m_chi chi'' + k_chi chi' + chi = 0`` and, for each wheelset ``i``,
    ``m_chi_i chi_i'' + d_i V^-1 chi_i' = 0`` (free motion; the right side ``-(sigma/ell) M_i`` of (54,23a) is a
    driving torque), with ``d_i = G kappa_oi rho_i / K``.

    Fields: ``m_w, k_w, m_chi, k_chi`` scalars (53,13), (53,18); ``m_chi_i, d_i`` arrays of shape ``(n,)``.
    """

    #: body vertical inertia group (53,13)
    m_w: Array = eqx.field(converter=as_array)
    #: body vertical damping group (53,18)
    k_w: Array = eqx.field(converter=as_array)
    #: body pitch inertia group (53,13)
    m_chi: Array = eqx.field(converter=as_array)
    #: body pitch damping group (53,18)
    k_chi: Array = eqx.field(converter=as_array)
    #: spin inertia group of each wheelset (53,13), ``(n,)``
    m_chi_i: Array = eqx.field(converter=lambda x: jnp.atleast_1d(as_array(x)))
    #: spin creep damping of each wheelset, ``G kappa_oi rho_i / K``, ``(n,)``
    d_i: Array = eqx.field(converter=lambda x: jnp.atleast_1d(as_array(x)))

    def __check_init__(self):
        for name in ("m_w", "m_chi", "m_chi_i"):
            require(getattr(self, name) > 0, f"LinearSymmetric: {name} must be > 0, got {getattr(self, name)}.")
        for name in ("k_w", "k_chi", "d_i"):
            require(getattr(self, name) >= 0, f"LinearSymmetric: {name} must be >= 0, got {getattr(self, name)}.")


def lateral_matrices(p: LinearLateral, V: ScalarLike) -> tuple[Array, Array, Array]:
    """Mass, damping and stiffness matrices of the lateral model (54,23b), ``q = (v, phi, psi)``.

    ``M = [[1, m_vphi, 0], [m_vphi, m_phi, 0], [0, 0, m_psi]]``, ``D = diag(1/V, k_phi, Gamma/V)``,
    ``K = [[C, 0, -1], [0, 1, 0], [Gamma, 0, Gamma A C]]``. ``V > 0`` is the dimensionless speed ``V_phys/W``.

    Example:
        >>> M, D, K = jr.lateral_matrices(p, 1.0)   # each (3, 3)
    """
    V = jnp.asarray(V, dtype=float)
    zero = jnp.zeros_like(p.C)
    one = jnp.ones_like(p.C)
    M = jnp.array([[one, p.m_vphi, zero], [p.m_vphi, p.m_phi, zero], [zero, zero, p.m_psi]])
    D = jnp.array([[1 / V, zero, zero], [zero, p.k_phi, zero], [zero, zero, p.Gamma / V]])
    K = jnp.array([[p.C, zero, -one], [zero, one, zero], [p.Gamma, zero, p.Gamma * p.A * p.C]])
    return M, D, K


def lateral_state_matrix(p: LinearLateral, V: ScalarLike) -> Array:
    """First-order state matrix ``J`` (6, 6) of ``x = (q, q')``: ``x' = J x``, ``J = [[0, I], [-M^-1 K, -M^-1 D]]``."""
    M, D, K = lateral_matrices(p, V)
    Minv = jnp.linalg.inv(M)
    top = jnp.concatenate([jnp.zeros((3, 3)), jnp.eye(3)], axis=1)
    bottom = jnp.concatenate([-Minv @ K, -Minv @ D], axis=1)
    return jnp.concatenate([top, bottom], axis=0)


def lateral_eigenvalues(p: LinearLateral, V: ScalarLike) -> Array:
    """The six eigenvalues (complex, dimensionless, per unit dimensionless time) of the lateral model at speed V.

    Stability at ``V`` means ``max Re(lambda) < 0``. Computed with a dense eigen-solver (use
    ``critical_speed`` for the stability boundary itself, which does not scan).
    """
    return jnp.linalg.eigvals(lateral_state_matrix(p, V))


def lateral_polynomial(p: LinearLateral) -> Array:
    """Characteristic polynomial ``det(lambda^2 M + lambda D + K)`` as a polynomial in lambda and ``u = 1/V``.

    Returns an array ``a`` of shape ``(7, 3)``: ``a[k, j]`` is the coefficient of ``lambda^(6-k) u^j``. From the
    structure of (54,23b), ``det = Gamma T22 + T33 (T11 T22 - m_vphi^2 lambda^4)`` with
    ``T11 = lambda^2 + u lambda + C``, ``T22 = m_phi lambda^2 + k_phi lambda + 1``,
    ``T33 = m_psi lambda^2 + Gamma u lambda + Gamma A C``.
    """
    z = jnp.zeros_like(p.C)
    rows = lateral_polynomial_terms(p)
    return jnp.array([row + [z] * (3 - len(row)) for row in rows])


def lateral_polynomial_terms(p: LinearLateral) -> list[list[Array]]:
    """:func:`lateral_polynomial` as nested lists, row ``k`` holding only the ``u``-degrees that occur
    (lengths 1, 2, 3, 3, 3, 2, 1: ``det M`` and ``det K`` do not depend on ``u``)."""
    C, A, G = p.C, p.A, p.Gamma
    mpsi, mphi, m, k = p.m_psi, p.m_phi, p.m_vphi, p.k_phi
    m2 = m * m
    return [
        [mpsi * (mphi - m2)],
        [k * mpsi, G * (mphi - m2) + mphi * mpsi],
        [A * C * G * (mphi - m2) + C * mphi * mpsi + mpsi, G * k + k * mpsi, G * mphi],
        [A * C * G * k + C * k * mpsi, A * C * G * mphi + C * G * mphi + G + mpsi, G * k],
        [A * C**2 * G * mphi + A * C * G + C * mpsi + G * mphi, A * C * G * k + C * G * k, G],
        [A * C**2 * G * k + G * k, A * C * G + C * G],
        [A * C**2 * G + G],
    ]


def symmetric_matrices(p: LinearSymmetric, V: ScalarLike) -> tuple[Array, Array, Array]:
    """Mass, damping, stiffness matrices (2+n square) of the symmetric model (54,23a), ``q = (w, chi, chi_i)``."""
    V = jnp.asarray(V, dtype=float)
    m = jnp.concatenate([jnp.stack([p.m_w, p.m_chi]), jnp.atleast_1d(p.m_chi_i)])
    d = jnp.concatenate([jnp.stack([p.k_w, p.k_chi]), jnp.atleast_1d(p.d_i) / V])
    kk = jnp.concatenate([jnp.ones(2), jnp.zeros_like(jnp.atleast_1d(p.d_i))])
    return jnp.diag(m), jnp.diag(d), jnp.diag(kk)


def symmetric_eigenvalues(p: LinearSymmetric, V: ScalarLike) -> Array:
    """Eigenvalues of the symmetric model (54,23a) at speed V (the spin modes give one zero eigenvalue each)."""
    M, D, K = symmetric_matrices(p, V)
    n = M.shape[0]
    Minv = jnp.linalg.inv(M)
    J = jnp.block([[jnp.zeros((n, n)), jnp.eye(n)], [-Minv @ K, -Minv @ D]])
    return jnp.linalg.eigvals(J)
