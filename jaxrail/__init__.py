"""jaxrail: differentiable railway vehicle-track interaction on straight track (de Pater's ORE theory) in JAX.

Levels of the theory (``docs/theory.md``, §1 Levels of the theory) and where they live:

- L0 linear dimensionless model (54,23): :mod:`jaxrail.models.linear`, stability in :mod:`jaxrail.stability`;
- L1 physical vehicle -> dimensionless groups (53), (54,21-26): :mod:`jaxrail.vehicle`, :mod:`jaxrail.dimensionless`;
- L2 contact mechanics (46): :mod:`jaxrail.contact`;
- L3 contact geometry (331-332): :mod:`jaxrail.profiles`, :mod:`jaxrail.geometry`.

Parameter studies on top of them, in :mod:`jaxrail.studies`: ``jr.sweep`` (chunked, sharded sweeps), ``jr.tune``
(optax and optimistix), ``jr.maximize_critical_speed`` and ``jr.solve_parameter``; the side module
:mod:`jaxrail.plot` draws the figures.

Importing jaxrail switches JAX to float64 (eigenvalues and critical speeds need it) and turns on JAX's persistent
compilation cache in a per-user directory (``JAXRAIL_CACHE_DIR`` moves it, ``JAXRAIL_CACHE_DIR=off`` turns it off).
It also selects XLA's quicker-compiling CPU kernel emitters (``XLA_FLAGS``; ``JAXRAIL_XLA_DEFAULTS=off`` keeps XLA's
defaults). All three are in :mod:`jaxrail.core.runtime`.

Result codes of every analysis are the one enumeration :class:`RESULT`, in words by :func:`result_name`.
"""

import typing as _typing

from .core import runtime as _runtime

_runtime.setup()  # XLA flags (before JAX creates its CPU backend), float64, the persistent compilation cache

from . import contact as contact  # noqa: E402
from . import examples as examples  # noqa: E402
from . import geometry as geometry  # noqa: E402
from . import profiles as profiles  # noqa: E402
from . import track as track  # noqa: E402
from .geometry import ContactLinearization as ContactLinearization  # noqa: E402
from .geometry import ContactTable as ContactTable  # noqa: E402
from .geometry import contact_geometry as contact_geometry  # noqa: E402
from .geometry import contact_linearization as contact_linearization  # noqa: E402
from .geometry import contact_table as contact_table  # noqa: E402
from .geometry import equivalent_conicity as equivalent_conicity  # noqa: E402
from .geometry import ConicityReport as ConicityReport  # noqa: E402
from .geometry import conicity_report as conicity_report  # noqa: E402
from .geometry import vehicle_with_profiles as vehicle_with_profiles  # noqa: E402
from .geometry import yaw_contact_lead as yaw_contact_lead  # noqa: E402
from .models.dimensionless import DimensionlessGroups as DimensionlessGroups  # noqa: E402
from .analysis.critical_speed import HuntingMode as HuntingMode  # noqa: E402
from .analysis.critical_speed import critical_speed_physical as critical_speed_physical  # noqa: E402
from .models.dimensionless import dimensionless as dimensionless  # noqa: E402
from .analysis.critical_speed import hunting_mode_physical as hunting_mode_physical  # noqa: E402
from .models import LinearLateral as LinearLateral  # noqa: E402
from .models import LinearSymmetric as LinearSymmetric  # noqa: E402
from .models import lateral_eigenvalues as lateral_eigenvalues  # noqa: E402
from .models import lateral_matrices as lateral_matrices  # noqa: E402
from .models import lateral_polynomial as lateral_polynomial  # noqa: E402
from .models import lateral_state_matrix as lateral_state_matrix  # noqa: E402
from .models import symmetric_eigenvalues as symmetric_eigenvalues  # noqa: E402
from .models import symmetric_matrices as symmetric_matrices  # noqa: E402
from .analysis.critical_speed import CriticalMode as CriticalMode  # noqa: E402
from .analysis.critical_speed import critical_mode as critical_mode  # noqa: E402
from .analysis.critical_speed import critical_speed as critical_speed  # noqa: E402
from .analysis.critical_speed import hurwitz_delta5 as hurwitz_delta5  # noqa: E402
from .analysis.critical_speed import is_stable as is_stable  # noqa: E402
from .vehicle import GRAVITY as GRAVITY  # noqa: E402
from .vehicle import Vehicle as Vehicle  # noqa: E402
from .geometry.vehicle_files import load_vehicle as load_vehicle  # noqa: E402
from .vehicle import save_vehicle as save_vehicle  # noqa: E402
from .studies.params import get_param as get_param  # noqa: E402
from .studies.params import set_param as set_param  # noqa: E402
from .studies.result import SweepResult as SweepResult  # noqa: E402
from .studies.result import load_sweep as load_sweep  # noqa: E402
from .studies.sweep import sweep as sweep  # noqa: E402

# L4-L5: the nonlinear models in the time domain (first order (52,8), suspended, second order (45,1))
from .geometry import CircularGeometry as CircularGeometry  # noqa: E402
from .models.first_order import FirstOrderModel as FirstOrderModel  # noqa: E402
from .models.suspended import SuspendedModel as SuspendedModel  # noqa: E402
from .models.bogie import BogieModel as BogieModel  # noqa: E402
from .models.second_order import SecondOrderModel as SecondOrderModel  # noqa: E402
from .vehicle import SuspendedVehicle as SuspendedVehicle  # noqa: E402
from .vehicle import BogieVehicle as BogieVehicle  # noqa: E402
from .geometry import TabulatedGeometry as TabulatedGeometry  # noqa: E402
from .analysis.linear_stability import linearize as linearize  # noqa: E402
from .analysis.linear_stability import linear_critical_speed as linear_critical_speed  # noqa: E402
from .analysis.linear_stability import linear_critical_mode as linear_critical_mode  # noqa: E402
from .analysis.linear_stability import LinearCriticalMode as LinearCriticalMode  # noqa: E402
from .analysis.linear_stability import speed_terms as speed_terms  # noqa: E402
from .analysis.hopf import SpeedTerms as SpeedTerms  # noqa: E402
from .models import AbstractVehicleModel as AbstractVehicleModel  # noqa: E402
from .models import Diagnostics as Diagnostics  # noqa: E402
from .models import AbstractWheelRailModel as AbstractWheelRailModel  # noqa: E402
from .models import SolverArgs as SolverArgs  # noqa: E402
from .core import RESULT as RESULT  # noqa: E402
from .core import result_name as result_name  # noqa: E402
from .models.wheel_rail import nadal_limit as nadal_limit  # noqa: E402

from .core.version import __version__ as __version__  # noqa: E402


# Names whose modules import diffrax (simulations) or optax/optimistix (design): imported on first use, so that
# `import jaxrail` and the critical-speed command do not pay for them. `from jaxrail import tune` works as usual.
_LAZY = {
    "TuneHistory": ".studies.design",
    "UnreachableTargetError": ".studies.design",
    "tune": ".studies.design",
    "maximize_critical_speed": ".studies.search",
    "solve_parameter": ".studies.search",
    "Simulation": ".analysis.simulation",
    "ensemble": ".analysis.simulation",
    "simulate": ".analysis.simulation",
    "stack_models": ".analysis.simulation",
    "BifurcationDiagram": ".analysis.bifurcation",
    "RampDown": ".analysis.bifurcation",
    "bifurcation_diagram": ".analysis.bifurcation",
    "ramp_down_critical_speed": ".analysis.bifurcation",
    "EquilibriumBranch": ".analysis.equilibria",
    "equilibrium_branch": ".analysis.equilibria",
    "LimitCycleBranch": ".analysis.limit_cycles",
    "NonlinearCriticalSpeed": ".analysis.limit_cycles",
    "limit_cycles": ".analysis.limit_cycles",
    "nonlinear_critical_mode": ".analysis.limit_cycles",
    "nonlinear_critical_speed": ".analysis.limit_cycles",
}

if _typing.TYPE_CHECKING:  # for type checkers and editors: the names above, as if imported here
    from .analysis.bifurcation import BifurcationDiagram, RampDown  # noqa: F401
    from .analysis.bifurcation import bifurcation_diagram, ramp_down_critical_speed  # noqa: F401
    from .analysis.equilibria import EquilibriumBranch, equilibrium_branch  # noqa: F401
    from .analysis.limit_cycles import LimitCycleBranch, NonlinearCriticalSpeed, limit_cycles  # noqa: F401
    from .analysis.limit_cycles import nonlinear_critical_mode, nonlinear_critical_speed  # noqa: F401
    from .analysis.simulation import Simulation, ensemble, simulate, stack_models  # noqa: F401
    from .studies.design import TuneHistory, UnreachableTargetError, tune  # noqa: F401
    from .studies.search import maximize_critical_speed, solve_parameter  # noqa: F401


# Old names of the one result enumeration RESULT: served with a DeprecationWarning.
_DEPRECATED = {
    "RESULTS": (".analysis.critical_speed", "_RESULTS", "jaxrail.RESULT (RESULTS.crossing is RESULT.ok)"),
    "STATUS": (".studies.result", "_STATUS", "jaxrail.RESULT (STATUS.nan is RESULT.nonfinite)"),
    "SimulationResult": (".analysis.simulation", "_SimulationResult", "jaxrail.RESULT (OK is RESULT.ok, ...)"),
}


def __getattr__(name):
    import importlib

    if name in _DEPRECATED:
        import warnings

        module, attr, use = _DEPRECATED[name]
        warnings.warn(f"jaxrail.{name} is deprecated; use {use}.", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(module, __name__), attr)
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value  # later look-ups are plain attribute access
        return value
    # jr.plot is a side module: imported (with matplotlib) on first use, never by the core.
    if name == "plot":
        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'jaxrail' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | {"plot"})
