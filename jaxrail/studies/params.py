"""Named parameters of a model PyTree: read and replace one quantity by name, for sweeps and design.

A name is either a field of the parameter Module (``"C"``, ``"rho0_wheel"``, ``"spring_rate"``) or, for a
:class:`~jaxrail.Vehicle`, one of the derived quantities engineers think in:

- ``semi_wheelbase`` [m]: half the distance between the outer axles; setting it scales every ``a_i`` by the same
  factor (so a two-axle vehicle gets ``a = (+s, -s)``);
- ``wheelbase`` [m]: twice that;
- ``effective_conicity`` [-]: ``lambda = gamma0 rho0*/(rho0* - rho0)`` (54,24 without ``b/r``); setting it changes
  ``gamma0`` with the radii kept.

A dotted name reaches into a nested Module: ``"vehicle.damper_rate"`` or ``"vehicle.rho0_wheel"`` on a model
holding a ``vehicle`` (models derive their quantities from their vehicle when evaluated, so any field can be set).
Setting a per-axle field with one number sets it on every axle. When a setting moves the centre of mass or the
weight (``axle_positions``, ``semi_wheelbase``, ``wheelbase``, ``body_mass``, ``wheelset_mass``), the wheel loads
follow the static balance again. Everything is pure JAX, so a setter can be vmapped and differentiated.
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax.numpy as jnp

from ..vehicle import GRAVITY, Vehicle, _static_wheel_loads
from ..vehicle.fields import field_rule, is_log_scale

__all__ = ["get_param", "set_param", "param_names", "is_positive_param", "param_rule"]

_LOAD_FIELDS = ("axle_positions", "body_mass", "wheelset_mass")
_DERIVED = ("semi_wheelbase", "wheelbase", "effective_conicity")

#: rules (:mod:`jaxrail.vehicle.fields`) of the names that are not fields of a vehicle class: the dimensionless
#: groups of :class:`~jaxrail.LinearLateral` and :func:`~jaxrail.dimensionless` (``k_phi >= 0`` may be 0), and the
#: derived names of a :class:`~jaxrail.Vehicle`
_OTHER_RULES = {
    "C": "+", "Gamma": "+", "m_psi": "+", "m_phi": "+", "k_phi": "0+", "W": "+", "A": "x", "m_vphi": "x",
    "semi_wheelbase": "+", "wheelbase": "+", "effective_conicity": "+",
}


def param_rule(name: str) -> str | None:
    """The rule of the named quantity: its field's in the vehicle tables (:mod:`jaxrail.vehicle.fields`:
    ``"+"``, ``"0+"``, ``"+inf"``, ...), a dimensionless group's or a derived name's; ``None`` if it has none.
    A dotted name (``"vehicle.yaw_damper_rate"``) by its last part.

    Example:
        >>> param_rule("vehicle.yaw_damper_rate")    # '0+': may be 0, so designed on a linear scale
    """
    last = name.rsplit(".", 1)[-1]
    return _OTHER_RULES[last] if last in _OTHER_RULES else field_rule(last)


def param_names(p) -> tuple[str, ...]:
    """The names :func:`set_param` accepts for ``p``: its fields, plus the derived names of a Vehicle."""
    names = tuple(f.name for f in dataclasses.fields(p))
    return names + (_DERIVED if isinstance(p, Vehicle) else ())


def is_positive_param(name: str) -> bool:
    """Whether the named quantity must be strictly positive, so that design keeps it so on a log scale (rules
    ``"+"``, ``"+inf"``, ``"angle"`` of :mod:`jaxrail.vehicle.fields`); a quantity that may be 0 (``damper_rate``,
    ``yaw_damper_rate``, ``cg_height``, ...) is not. A dotted name (``"vehicle.yaw_damper_rate"``) by its last
    part."""
    return is_log_scale(param_rule(name))


def _check_name(p, name):
    if "." in name:
        head, rest = name.split(".", 1)
        _check_name(p, head)
        sub = getattr(p, head)
        if not dataclasses.is_dataclass(sub):
            raise ValueError(f"parameter {name!r}: {head!r} of {type(p).__name__} is not a Module with fields.")
        _check_name(sub, rest)
        return
    if name not in param_names(p):
        raise ValueError(
            f"unknown parameter {name!r} for {type(p).__name__}; valid names are {list(param_names(p))}."
        )


def get_param(p, name: str):
    """Value of the named quantity of ``p`` (an array).

    Example:
        >>> get_param(jr.examples.two_axle(), "semi_wheelbase")   # 4.5
    """
    _check_name(p, name)
    if "." in name:
        head, rest = name.split(".", 1)
        return get_param(getattr(p, head), rest)
    if name == "semi_wheelbase":
        return jnp.max(jnp.abs(p.axle_positions))
    if name == "wheelbase":
        return jnp.max(p.axle_positions) - jnp.min(p.axle_positions)
    if name == "effective_conicity":
        return p.gamma0 / (1.0 - p.rho0 / p.rho0_wheel)
    return getattr(p, name)


def _replace(p, name, value):
    leaf = getattr(p, name)
    value = jnp.broadcast_to(jnp.asarray(value, dtype=leaf.dtype), leaf.shape)
    return eqx.tree_at(lambda q: getattr(q, name), p, value)


def set_param(p, name: str, value):
    """A copy of ``p`` with the named quantity set to ``value`` (pure, jittable, differentiable in ``value``).

    Example:
        >>> veh = set_param(jr.examples.two_axle(), "semi_wheelbase", 3.0)
        >>> veh.axle_positions   # [3., -3.]
    """
    _check_name(p, name)
    if "." in name:
        head, rest = name.split(".", 1)
        return eqx.tree_at(lambda q: getattr(q, head), p, set_param(getattr(p, head), rest, value))
    value = jnp.asarray(value, dtype=float)
    if name in ("semi_wheelbase", "wheelbase"):
        p = _replace(p, "axle_positions", p.axle_positions * (value / get_param(p, name)))
    elif name == "effective_conicity":
        p = _replace(p, "gamma0", value * (1.0 - p.rho0 / p.rho0_wheel))
    else:
        p = _replace(p, name, value)
    if isinstance(p, Vehicle) and name in _LOAD_FIELDS + ("semi_wheelbase", "wheelbase"):
        weight = GRAVITY * (p.body_mass + jnp.sum(p.wheelset_mass))
        p = eqx.tree_at(lambda q: q.wheel_loads, p, _static_wheel_loads(weight, p.axle_positions))
    return p
