"""Independent reference for the critical speed: dense numpy eigenvalue scan + scipy brentq (what a user writes)."""

import numpy as np
import scipy.optimize as so


def max_real_part(d, V):
    M = np.array([[1, d["m_vphi"], 0], [d["m_vphi"], d["m_phi"], 0], [0, 0, d["m_psi"]]])
    D = np.diag([1 / V, d["k_phi"], d["Gamma"] / V])
    K = np.array([[d["C"], 0, -1], [0, 1, 0], [d["Gamma"], 0, d["Gamma"] * d["A"] * d["C"]]])
    Mi = np.linalg.inv(M)
    J = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ D]])
    return np.max(np.linalg.eigvals(J).real)


def scan_critical_speed(d, speeds=None):
    """Lowest sign change of max Re(lambda) on a log grid, refined by brentq; inf if none, 0 if unstable first."""
    speeds = np.geomspace(1e-3, 1e3, 2000) if speeds is None else speeds
    f = np.array([max_real_part(d, V) for V in speeds])
    idx = np.nonzero(f >= 0)[0]
    if len(idx) == 0:
        return np.inf
    i = idx[0]
    if i == 0:
        return 0.0
    return so.brentq(lambda V: max_real_part(d, V), speeds[i - 1], speeds[i], xtol=1e-15, rtol=1e-15)


def random_parameters(rng, coupled=True):
    d = dict(
        C=rng.uniform(0.05, 1.5),
        A=rng.uniform(0.3, 1.0),
        Gamma=rng.uniform(0.05, 1.0),
        m_psi=rng.uniform(0.02, 1.0),
        m_phi=rng.uniform(0.2, 3.0),
        k_phi=rng.uniform(0.02, 1.5),
    )
    d["m_vphi"] = rng.uniform(-0.9, 0.9) * np.sqrt(d["m_phi"]) if coupled else 0.0
    return d


def first_crossing(growth, lo, hi, n=400):
    """First sign change of ``growth(V)`` (e.g. the largest real part of a model's eigenvalues) on ``n`` equidistant
    speeds in ``[lo, hi]``, polished by brentq: the independent reference for any model's critical speed."""
    Vs = np.linspace(lo, hi, n)
    g = np.array([growth(V) for V in Vs])
    k = int(np.argmax(g > 0))
    assert k > 0 and g[k] > 0, "no crossing in the scan"
    return so.brentq(growth, Vs[k - 1], Vs[k], xtol=1e-13, rtol=1e-14)
