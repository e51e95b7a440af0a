"""Ground floor: the physical vehicle (SI units, validated at construction) and the formulas shared by the levels.

- :class:`Vehicle`: the report's rigid frame on ``n`` rigidly guided wheelsets;
- :class:`SuspendedVehicle`, :class:`BogieVehicle`: elastically guided wheelsets, under one frame or in bogies;
- :mod:`~jaxrail.vehicle.fields`: one field table per class (unit, meaning, rule, default, per axle), read by the
  checks (:func:`check_vehicle`), the vehicle files, the ``repr`` and the design box of :func:`jaxrail.tune`;
- :mod:`~jaxrail.vehicle.io`: vehicle files (TOML): reading and checking them, :func:`save_vehicle`;
- :mod:`~jaxrail.vehicle.formulas`: inertias (44,5), (52,6)-(52,7) and the contact curvature sum (46,15).
"""

from .formulas import FrameInertias as FrameInertias
from .formulas import curvature_sum as curvature_sum
from .formulas import frame_inertias as frame_inertias
from .io import save_vehicle as save_vehicle
from .check import check_vehicle as check_vehicle
from .vehicle import GRAVITY as GRAVITY
from .vehicle import Vehicle as Vehicle
from .suspended import SuspendedVehicle as SuspendedVehicle
from .bogie import BogieVehicle as BogieVehicle
from .vehicle import _static_wheel_loads as _static_wheel_loads
