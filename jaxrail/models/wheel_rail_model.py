"""The base class of the vehicle models with wheel-rail contact: the options they share and what follows from them.

:class:`AbstractWheelRailModel` carries the creep law, the wheelset geometry, the track input, the flange spring,
the creep scale and the creep patch as fields, validates them once, and derives from the vehicle at evaluation
(never a stale copy) the creep law in use, the contact geometry in use, the vehicle's contact data with the
geometry's own central values (:func:`jaxrail.models.wheel_rail.central_contact`), the flange clearance and the
solver's largest step. A concrete model (one file) adds its coordinates and equations; the wheel-rail forces are
the functions of :mod:`jaxrail.models.wheel_rail`, the frame's of :mod:`jaxrail.models.frame`.
"""

from __future__ import annotations

import abc
from typing import ClassVar, Literal

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..contact import AbstractCreepLaw, Chartet
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, host, is_concrete, require
from ..geometry.wheelset import AbstractWheelsetGeometry, CircularGeometry
from ..track import PerfectTrack
from ..vehicle import Vehicle, check_vehicle
from . import wheel_rail as wr
from .base import AbstractVehicleModel, SolverArgs
from .frame import frame_potential, track_potential

__all__ = ["AbstractWheelRailModel", "AbstractRigidFrameModel", "PATCHES"]

PATCHES = ("circular", "hertz")  #: the creep patches of :func:`jaxrail.models.wheel_rail.creep_patch`


class AbstractWheelRailModel(AbstractVehicleModel):
    """A vehicle model whose wheelsets run on the rails through the nonlinear wheel-rail contact.

    Fields (shared by every such model; the arguments of the concrete classes):

    - ``vehicle``: the vehicle description (SI; every field an array leaf, sweepable);
    - ``creep``: a creep law (:class:`jaxrail.contact.AbstractCreepLaw`), or ``None`` for Chartet's law (46,19)
      with the vehicle's friction;
    - ``geometry``: an :class:`jaxrail.geometry.AbstractWheelsetGeometry`, or ``None`` for the circular profiles of
      the vehicle's ``gamma0, rho0, rho0*, contact_half_distance, rolling_radius``. A given geometry is the one
      source of the rolling radius, contact arm and angle at the centre (:attr:`contact_vehicle`);
    - ``track``: a track input (:mod:`jaxrail.track`), default the perfect track;
    - ``flange_stiffness``: the deadband flange spring ``k_f`` [N/m] (>= 0; 0 switches it off). Its clearance is
      the vehicle's ``half_clearance`` [m] (the constructors' ``flange_clearance=`` sets that field);
    - ``creep_scale``: a factor (>= 0) on every creep force (0 removes creep, e.g. for an energy check);
    - ``patch``: ``"circular"`` or ``"hertz"``, the creep patch (:func:`jaxrail.models.wheel_rail.creep_patch`).
    """

    vehicle: eqx.Module
    creep: AbstractCreepLaw | None
    geometry: AbstractWheelsetGeometry | None
    track: eqx.Module
    flange_stiffness: Array
    creep_scale: Array
    patch: str = eqx.field(static=True)

    # -- what a concrete model says about its vehicle ---------------------------------------------------------------
    @staticmethod
    @abc.abstractmethod
    def contact_data(vehicle):
        """The part of ``vehicle`` that carries the contact data (``rolling_radius``, ``contact_half_distance``,
        ``gamma0``, ``rho0``, ``rho0_wheel``, ``half_clearance``, the wheel loads and the elastic constants)."""

    # -- construction ---------------------------------------------------------------------------------------------
    vehicle_class: ClassVar[type]  #: the vehicle description the model takes
    vehicle_hint: ClassVar[str] = ""  #: what to use instead, for the error message of a wrong description
    #: wheel-rail models: creepages ~ 1/V, gyroscopic and spin terms ~ V, the rest independent of V
    speed_structure: ClassVar[bool] = True

    def __init__(self, vehicle, creep: AbstractCreepLaw | None = None, *,
                 geometry: AbstractWheelsetGeometry | None = None, track=None, flange_stiffness: ArrayLike = 2.0e7,
                 flange_clearance: ArrayLike | None = None, creep_scale: ArrayLike = 1.0,
                 patch: Literal["circular", "hertz"] = "circular"):
        name = type(self).__name__
        if not isinstance(vehicle, self.vehicle_class):
            raise ValueError(f"{name}: vehicle must be a jaxrail.{self.vehicle_class.__name__}{self.vehicle_hint}, "
                             f"got {type(vehicle).__name__}.")
        if creep is not None and not isinstance(creep, AbstractCreepLaw):
            raise ValueError(f"{name}: creep must be a creep law (jaxrail.contact.AbstractCreepLaw), got "
                             f"{type(creep).__name__}.")
        if patch not in PATCHES:
            raise ValueError(f"{name}: patch must be 'circular' or 'hertz', got {patch!r}.")
        if geometry is not None and not isinstance(geometry, AbstractWheelsetGeometry):
            raise ValueError(f"{name}: geometry must be a CircularGeometry or TabulatedGeometry.")
        track = PerfectTrack() if track is None else track
        if not callable(track):
            raise ValueError(f"{name}: track must be a track input, track(s) -> (alignment, level, cross_level).")
        if flange_clearance is not None:  # the one clearance: the vehicle's field
            vehicle = eqx.tree_at(lambda v: self.contact_data(v).half_clearance, vehicle, as_array(flange_clearance))
        self.vehicle = vehicle
        self.creep = creep
        self.geometry = geometry
        self.track = track
        self.flange_stiffness = as_array(flange_stiffness)
        self.creep_scale = as_array(creep_scale)
        self.patch = patch

    def __check_init__(self):
        name = type(self).__name__
        require(self.flange_stiffness >= 0, f"{name}: flange_stiffness must be >= 0 [N/m]", got=self.flange_stiffness)
        require(self.flange_clearance > 0, f"{name}: flange_clearance must be > 0 [m]", got=self.flange_clearance)
        require(self.creep_scale >= 0, f"{name}: creep_scale must be >= 0", got=self.creep_scale)
        if self.geometry is None:
            require(jnp.isfinite(self.contact_data(self.vehicle).rho0_wheel), f"{name}: the default circular "
                    "geometry needs a finite rho0_wheel (a hollow tread); for a cone pass "
                    "geometry=jr.TabulatedGeometry.from_profiles(...)", got=self.contact_data(self.vehicle).rho0_wheel)

    # -- derived from the vehicle at evaluation ---------------------------------------------------------------------
    @property
    def creep_law(self) -> AbstractCreepLaw:
        """The creep law in use: ``creep``, or Chartet's law (46,19) with the vehicle's friction."""
        return Chartet(mu=self.contact_data(self.vehicle).friction) if self.creep is None else self.creep

    @property
    def contact_geometry(self) -> AbstractWheelsetGeometry:
        """The wheelset geometry in use: ``geometry``, or the circular profiles of the vehicle's contact data."""
        if self.geometry is None:
            return CircularGeometry.from_vehicle(self.contact_data(self.vehicle))
        return self.geometry

    @property
    def contact_vehicle(self):
        """The vehicle's contact data with a given geometry's rolling radius, contact half distance and contact
        angle at the centre (:func:`jaxrail.models.wheel_rail.central_contact`); unchanged without a geometry."""
        return wr.central_contact(self.contact_data(self.vehicle), self.geometry)

    @property
    def flange_clearance(self) -> Array:
        """The flange spring's clearance: the vehicle's ``half_clearance`` [m]."""
        return self.contact_data(self.vehicle).half_clearance

    @property
    def n_axles(self) -> int:
        return self.vehicle.n_axles

    @property
    def n_wheelsets(self) -> int:
        return self.vehicle.n_axles

    @property
    def max_step(self) -> float:
        """``inf`` on the perfect track, 0.01 s on any other track input (so that the solver sees its features)."""
        return float("inf") if isinstance(self.track, PerfectTrack) else 0.01

    def creep_forces(self, coefficients=None):
        """``(nu_x, nu_y, spin, N) -> (Tx, Ty)`` [N]: the creep law in use on the creep patch of the contact data
        (:func:`jaxrail.models.wheel_rail.creep_patch`), times ``creep_scale``; ``coefficients`` Kalker's
        coefficients of the patch (3,) when precomputed (:meth:`solver_args`)."""
        patch_at = wr.creep_patch(self.contact_vehicle, self.patch, coefficients)
        return wr.scaled_creep(self.creep_law, patch_at, self.creep_scale)

    def solver_args(self, speed: ArrayLike, acceleration: ArrayLike = 0.0) -> SolverArgs:
        """The :class:`jaxrail.models.SolverArgs` with Kalker's coefficients of the creep patch, computed once per
        solve (they depend on the vehicle only)."""
        return SolverArgs(as_array(speed), as_array(acceleration),
                          creep_coefficients=wr.creep_coefficients(self.contact_vehicle, self.patch))

    def check(self) -> None:
        """Raise ``ValueError`` for physically impossible parameters (concrete values, every element of a batched
        model; a no-op when traced): the vehicle's field table and preconditions
        (:func:`jaxrail.vehicle.check_vehicle`), the flange spring and the model's own options
        (:meth:`check_options`)."""
        if not is_concrete(self):
            return
        require(host(self.flange_stiffness) >= 0, "flange_stiffness must be >= 0 [N/m]", got=self.flange_stiffness)
        check_vehicle(self.vehicle)
        self.check_options()

    def check_options(self) -> None:
        """Concrete checks of a model's own options beyond the vehicle's (none here)."""


class AbstractRigidFrameModel(AbstractWheelRailModel):
    """A wheel-rail model of the report's vehicle: one rigid frame on rigidly guided wheelsets (a
    :class:`jaxrail.Vehicle`), optionally on a laterally flexible track.

    Fields besides those of :class:`AbstractWheelRailModel` (static: they fix the equations and the state):
    ``gyroscopic`` (the wheelsets' gyroscopic terms), ``spin_creep`` (the geometric spin ``-+ sin(gamma)/r``
    (46,14) passed to the creep law) and ``flexible_track`` (whether the state carries the track's lateral
    deflections ``d_i``; ``None`` at construction: whether the vehicle's ``track_lateral_stiffness`` is finite,
    which needs a concrete vehicle).
    """

    vehicle: Vehicle
    gyroscopic: bool = eqx.field(static=True)
    spin_creep: bool = eqx.field(static=True)
    flexible_track: bool = eqx.field(static=True)

    @property
    def speed_structure(self) -> bool:
        """On a rigid track the state matrix is ``J0 + J1/V + J2 V``; a flexible track's massless deflections
        follow from the creep forces, which makes their rates rational in ``V`` (the scan is used there)."""
        return not self.flexible_track

    vehicle_class: ClassVar[type] = Vehicle

    def __init__(self, vehicle: Vehicle, creep: AbstractCreepLaw | None = None, *, gyroscopic: bool = False,
                 spin_creep: bool = False, flexible_track: bool | None = None, **options):
        super().__init__(vehicle, creep, **options)
        self.gyroscopic = bool(gyroscopic)
        self.spin_creep = bool(spin_creep)
        if flexible_track is None:
            cr = vehicle.track_lateral_stiffness
            if not is_concrete(cr):
                raise ValueError(f"{type(self).__name__}: the vehicle is traced, so whether its track is flexible "
                                 "cannot be read from track_lateral_stiffness; pass flexible_track=True or False.")
            flexible_track = bool(np.all(np.isfinite(np.asarray(cr))))
        self.flexible_track = bool(flexible_track)

    def __check_init__(self):
        self.check_options()

    @staticmethod
    def contact_data(vehicle):
        return vehicle

    @property
    def n_track(self) -> int:
        """Number of track deflections ``d_i`` in the state: ``n`` with a flexible track, else 0."""
        return self.n_wheelsets if self.flexible_track else 0

    def frame_potential(self, q5, w_i, phi_i, y, d) -> Array:
        """The frame's potential energy [J] (:func:`jaxrail.models.frame.frame_potential`) at ``q5 = (v, phi, psi,
        w, chi)`` on axles at heave ``w_i``, roll ``phi_i`` and shifts ``y``, plus the track springs at the
        deflections ``d`` with a flexible track."""
        U = frame_potential(self.contact_vehicle, q5, w_i, phi_i, y, self.flange_stiffness, self.flange_clearance)
        if self.flexible_track:
            U = U + track_potential(self.vehicle.track_lateral_stiffness, d)
        return U

    def check_options(self) -> None:
        """A rigid-track model (``flexible_track=False``) needs ``track_lateral_stiffness = inf`` (checked at
        construction and by :meth:`check`; skipped when traced)."""
        if not self.flexible_track:
            require(jnp.isinf(self.vehicle.track_lateral_stiffness), f"{type(self).__name__}: flexible_track=False "
                    "needs a rigid track (track_lateral_stiffness = inf); pass flexible_track=True for a finite "
                    "track_lateral_stiffness", got=self.vehicle.track_lateral_stiffness)
