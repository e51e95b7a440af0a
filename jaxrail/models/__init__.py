"""The models: the linear dimensionless model (54,23), the dimensionless mapping (53), (54,21-26), and the nonlinear
vehicle models on the contract :class:`AbstractVehicleModel` (:mod:`jaxrail.models.base`)."""

from .base import AbstractVehicleModel as AbstractVehicleModel
from .base import Diagnostics as Diagnostics
from .base import SolverArgs as SolverArgs
from .wheel_rail_model import AbstractWheelRailModel as AbstractWheelRailModel

from .linear import LinearLateral as LinearLateral
from .linear import LinearSymmetric as LinearSymmetric
from .linear import lateral_eigenvalues as lateral_eigenvalues
from .linear import lateral_matrices as lateral_matrices
from .linear import lateral_polynomial as lateral_polynomial
from .linear import lateral_state_matrix as lateral_state_matrix
from .linear import symmetric_eigenvalues as symmetric_eigenvalues
from .linear import symmetric_matrices as symmetric_matrices
from .first_order import FirstOrderModel as FirstOrderModel
from .suspended import SuspendedModel as SuspendedModel
from .bogie import BogieModel as BogieModel
from .second_order import SecondOrderModel as SecondOrderModel
