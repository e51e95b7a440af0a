"""The command line's own compiled programs, kept on disk by :class:`jaxrail.core.runtime.stored_jit` so that a
repeated command skips tracing. This module imports JAX: the commands import it when they run, never for
``--help``."""

from __future__ import annotations

from ..analysis.critical_speed import critical_mode
from ..core.runtime import stored_jit
from ..models.dimensionless import dimensionless

__all__ = ["critical_speed_report"]


@stored_jit
def critical_speed_report(veh):
    """The numbers of ``jaxrail critical-speed``: the dimensionless groups and the critical mode, in one program."""
    grp = dimensionless(veh)
    lat, mode = grp.lateral, critical_mode(grp.lateral)
    return (lat.C, lat.A, lat.Gamma, lat.m_psi, lat.m_phi, lat.m_vphi, lat.k_phi, grp.W, grp.ell, grp.kappa,
            mode.speed, mode.frequency, mode.wavelength, mode.result)
