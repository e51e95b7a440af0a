"""The one result-code enumeration of jaxrail, shared by critical speeds, sweeps and simulations.

:class:`RESULT` is an :class:`enum.IntEnum`: every code *is* a Python ``int``. It can be produced inside ``jit`` and
``vmap`` (``jnp.where(bad, RESULT.failed, RESULT.ok)`` gives the same weakly typed integer array as plain ints),
stored in the ``int8`` status arrays of sweeps and in files, compared with codes read back from them
(``status == RESULT.ok``) and passed to ``int()``, NumPy and JSON unchanged. An ``equinox.Enumeration`` (the kind
diffrax's and optimistix's ``RESULTS`` are) is a PyTree of an ``int32`` array with messages: it is the better tool
for a solver that reports *why* it failed through ``error_if``, but its items are not integers, cannot go into an
``int8`` array or a ``.npy`` file without reaching into the item, and compare only with items of the same
enumeration. jaxrail's codes leave every computation as stored integers, so they are integers.

:func:`result_name` is the one place where codes become words; ``context="critical_speed"`` gives the wording of
critical-speed results (``crossing`` for ``ok``, ...).

========================  ====  ==========================================================================
name                      code  meaning
========================  ====  ==========================================================================
``ok``                    0     a value was computed: a finite critical speed, a sweep point, a finished run
``stable``                1     no crossing: stable at every speed (``V_c = inf``) or in the interval scanned
``unstable_at_low_speed`` 2     unstable at the lowest speed (``V_c = 0``)
``failed``                3     invalid parameters, a numerical or solver failure, or a user's ``failed=``
``nonfinite``             4     a NaN (or a non-finite state) where a number was expected
``derailed``              5     a wheelset left the rails (terminating event of a simulation)
``nadal``                 6     the run finished but ``Y/Q`` exceeded Nadal's limit (derailment risk)
``error``                 7     a sweep chunk raised an exception; its points carry NaN
``returned``              8     a limit-cycle branch came back to the centred state
``incomplete``            9     a limit-cycle branch reached its point limit inside the interval
``unresolved``            10    a limit-cycle branch ended without a stable cycle (no nonlinear critical speed)
========================  ====  ==========================================================================

Example:
    >>> codes = jnp.where(jnp.isnan(V), RESULT.nonfinite, RESULT.ok).astype(jnp.int8)
    >>> result_name(codes)            # ['ok', 'non-finite', ...]
    >>> result_name(RESULT.ok, context="critical_speed")   # 'crossing'
"""

from __future__ import annotations

import enum
import warnings

import numpy as np

__all__ = ["RESULT", "result_name", "results_summary"]


class RESULT(enum.IntEnum):
    """Result codes (integers, usable inside ``jit``); see the module docstring for their meanings.

    ``RESULT.names`` maps each code (an ``int``) to its words, as :func:`result_name` gives them.
    """

    ok = 0
    stable = 1
    unstable_at_low_speed = 2
    failed = 3
    nonfinite = 4
    derailed = 5
    nadal = 6
    error = 7
    returned = 8
    incomplete = 9
    unresolved = 10


# the words: the general ones, and those of a critical-speed result where they differ
_WORDS = {RESULT.ok: "ok", RESULT.stable: "stable", RESULT.unstable_at_low_speed: "unstable at low speed",
          RESULT.failed: "failed", RESULT.nonfinite: "non-finite", RESULT.derailed: "derailed",
          RESULT.nadal: "Nadal Y/Q limit exceeded", RESULT.error: "error",
          RESULT.returned: "returned to the centred state", RESULT.incomplete: "point limit reached",
          RESULT.unresolved: "no stable cycle on the branch"}
_CONTEXT_WORDS = {
    "critical_speed": {RESULT.ok: "crossing", RESULT.stable: "stable at every speed",
                       RESULT.unstable_at_low_speed: "unstable at vanishing speed", RESULT.failed: "failed"},
}
RESULT.names = {int(k): v for k, v in _WORDS.items()}  # not a member: an attribute of the class


def result_name(code, context: str | None = None) -> str | list:
    """Words for a code, or a (nested) list of words for an array of codes.

    ``context="critical_speed"`` words the codes of :func:`jaxrail.critical_mode` as a critical speed's result
    (``"crossing"``, ``"stable at every speed"``, ``"unstable at vanishing speed"``, ``"failed"``); other codes keep
    their general words. An unknown code gives ``"unknown code N"``.

    Example:
        >>> result_name(3), result_name([0, 5]), result_name(0, context="critical_speed")
        ('failed', ['ok', 'derailed'], 'crossing')
    """
    if context is not None and context not in _CONTEXT_WORDS:
        raise ValueError(f"result_name: unknown context {context!r}; known: {sorted(_CONTEXT_WORDS)}.")
    c = np.asarray(code)
    if c.ndim == 0:
        k = int(c)
        words = _CONTEXT_WORDS.get(context, {}).get(k) or _WORDS.get(k)
        return words if words is not None else f"unknown code {k}"
    return [result_name(x, context) for x in c]


def results_summary(code, context: str | None = None) -> str:
    """``"ok"`` for one code; ``"60 ok, 4 Nadal Y/Q limit exceeded"`` (counts in words) for several."""
    c = np.asarray(code)
    if c.size == 1:
        return str(result_name(c.reshape(()), context))
    values, counts = np.unique(c, return_counts=True)
    return ", ".join(f"{n} {result_name(v, context)}" for v, n in zip(values, counts))


def deprecated_aliases(module: str, **aliases):
    """A module ``__getattr__`` serving old names with a ``DeprecationWarning``: ``name=(value, what to use)``.

    Example (at the end of a module)::

        __getattr__ = deprecated_aliases(__name__, STATUS=(_STATUS, "jaxrail.RESULT"))
    """

    def __getattr__(name):
        if name in aliases:
            value, use = aliases[name]
            warnings.warn(f"{module}.{name} is deprecated; use {use}.", DeprecationWarning, stacklevel=2)
            return value
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__
