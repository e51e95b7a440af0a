"""The vehicle models of the command line, by their ``--model`` name, and the built-in vehicles they run on.

================  ==================================  ===================================  ======================
``--model``       class                               vehicle                              built-in example
================  ==================================  ===================================  ======================
``first-order``   :class:`jaxrail.FirstOrderModel`    :class:`jaxrail.Vehicle`             ``two_axle``
``second-order``  :class:`jaxrail.SecondOrderModel`   :class:`jaxrail.Vehicle`             ``two_axle``
``suspended``     :class:`jaxrail.SuspendedModel`     :class:`jaxrail.SuspendedVehicle`    ``two_axle_elastic``
``bogie``         :class:`jaxrail.BogieModel`         :class:`jaxrail.BogieVehicle`        ``bogie_coach``
================  ==================================  ===================================  ======================

A command that takes ``--model`` runs the model that fits its vehicle when the option is left out
(:func:`select` with ``name=None``); a name that does not fit the vehicle is refused with a message that names the
one to pass. Like every module of :mod:`jaxrail.cli`, this one imports only the standard library at module level;
:func:`model_class` imports the models when a command builds one.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ModelEntry", "MODELS", "MODEL_NAMES", "examples_of", "select", "model_class", "vehicle_kind"]


@dataclass(frozen=True)
class ModelEntry:
    """One ``--model`` name: the vehicle class it runs on and how the commands' summaries name it."""

    name: str  #: the command-line name, e.g. ``"second-order"``
    vehicle: str  #: the class of :mod:`jaxrail.vehicle` it runs on: ``Vehicle``, ``SuspendedVehicle``, ``BogieVehicle``
    words: str  #: the model in a command's summary, e.g. ``"first-order (52,8)"``
    examples: tuple[str, ...]  #: the built-in vehicles of that class (functions of :mod:`jaxrail.examples`)

    @property
    def rigid(self) -> bool:
        """Whether the model runs on a :class:`jaxrail.Vehicle`: rigidly guided axles, which may run on real
        profiles (a contact table) and have the linear core (54,23b)."""
        return self.vehicle == "Vehicle"


MODELS = {
    "first-order": ModelEntry("first-order", "Vehicle", "first-order (52,8)", ("two_axle",)),
    "second-order": ModelEntry("second-order", "Vehicle", "second-order (45,1)", ("two_axle",)),
    "suspended": ModelEntry("suspended", "SuspendedVehicle", "suspended (elastically guided wheelsets)",
                            ("two_axle_elastic",)),
    "bogie": ModelEntry("bogie", "BogieVehicle", "bogie vehicle (body, bogie frames, wheelsets)", ("bogie_coach",)),
}
MODEL_NAMES = tuple(MODELS)

#: how an error message describes a vehicle of each class
_VEHICLE_WORDS = {
    "Vehicle": "a rigidly guided vehicle (jaxrail.Vehicle)",
    "SuspendedVehicle": "a vehicle on elastically guided wheelsets (jaxrail.SuspendedVehicle)",
    "BogieVehicle": "a bogie vehicle (jaxrail.BogieVehicle)",
}


def examples_of(names=MODEL_NAMES) -> tuple[str, ...]:
    """The built-in vehicles that the models ``names`` run on, sorted."""
    return tuple(sorted({e for n in names for e in MODELS[n].examples}))


def vehicle_kind(vehicle) -> str | None:
    """The class name of ``vehicle`` in the registry (``Vehicle``, ``SuspendedVehicle``, ``BogieVehicle``), or
    ``None`` for a vehicle of none of them."""
    from ..vehicle import BogieVehicle, SuspendedVehicle, Vehicle

    for cls in (Vehicle, SuspendedVehicle, BogieVehicle):
        if isinstance(vehicle, cls):
            return cls.__name__
    return None


def select(name: str | None, vehicle, title: str, allowed=MODEL_NAMES) -> ModelEntry:
    """The entry of ``--model name`` for ``vehicle`` (``title``: how the command names it, e.g. ``example
    bogie_coach`` or a file name); ``name=None``: the model of ``allowed`` that fits the vehicle.

    Raises ValueError when the model does not fit the vehicle, with the ``--model`` name to pass.
    """
    kind = vehicle_kind(vehicle)
    fits = [n for n in allowed if MODELS[n].vehicle == kind]
    if name is None:
        if not fits:
            raise ValueError(f"{title} is {_VEHICLE_WORDS.get(kind, type(vehicle).__name__)}, which none of "
                             f"the models {', '.join(allowed)} runs on.")
        return MODELS[fits[0]]
    entry = MODELS[name]
    if entry.vehicle != kind:
        fix = f"pass --model {' or --model '.join(fits)}, or leave --model out" if fits else "give another vehicle"
        raise ValueError(f"--model {name} runs on {_VEHICLE_WORDS[entry.vehicle]}, but {title} is "
                         f"{_VEHICLE_WORDS.get(kind, type(vehicle).__name__)}: {fix}.")
    return entry


def model_class(name: str) -> type:
    """The model class of ``--model name`` (imports the models)."""
    from ..models.bogie import BogieModel
    from ..models.first_order import FirstOrderModel
    from ..models.second_order import SecondOrderModel
    from ..models.suspended import SuspendedModel

    return {"first-order": FirstOrderModel, "second-order": SecondOrderModel, "suspended": SuspendedModel,
            "bogie": BogieModel}[name]
