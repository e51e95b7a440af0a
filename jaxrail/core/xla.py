"""XLA compiler settings that ``import jaxrail`` applies: quicker CPU compilation of the vehicle models.

jaxrail's programs (vector fields differentiated by ``jax.jacfwd``, solvers with their Newton loops) are many small
fused kernels, and on the CPU most of a first call is their compilation. XLA's element-wise emitters compile these
kernels in about 60 % of the time of its default fusion emitters, and the compiled code ran as fast or faster
(measured on 2 cores: a linear critical speed 9.2 -> 6.7 s, a first nonlinear simulation 8.9 -> 5.7 s, results
equal to round-off). So ``import jaxrail`` adds ``--xla_cpu_use_fusion_emitters=false`` to ``XLA_FLAGS``.

- The flag only affects the CPU backend; GPU compilation is unchanged.
- It takes effect only if JAX has not yet created its CPU backend: import jaxrail before the first JAX computation.
- A setting of the same flag already in ``XLA_FLAGS`` is left as it is; ``JAXRAIL_XLA_DEFAULTS=off`` (or ``0``,
  ``false``, ``no``, ``none``) adds nothing.
"""

from __future__ import annotations

import os

__all__ = ["XLA_ENV", "CPU_FLAGS", "apply_xla_defaults"]

XLA_ENV = "JAXRAIL_XLA_DEFAULTS"  #: environment variable that turns jaxrail's XLA flags off (``off``/``0``)
CPU_FLAGS = ("--xla_cpu_use_fusion_emitters=false",)  #: the flags ``import jaxrail`` adds to ``XLA_FLAGS``
_OFF = frozenset({"0", "off", "false", "no", "none"})


def apply_xla_defaults() -> tuple[str, ...]:
    """Add :data:`CPU_FLAGS` to the ``XLA_FLAGS`` environment variable; returns the flags added.

    A flag whose name ``XLA_FLAGS`` already sets is skipped, and nothing is added when ``JAXRAIL_XLA_DEFAULTS`` is
    ``off``. Called by ``import jaxrail``; effective for a CPU backend that JAX creates afterwards.

    Example:
        >>> import os; os.environ["JAXRAIL_XLA_DEFAULTS"] = "off"   # before importing jaxrail: XLA's defaults
    """
    if os.environ.get(XLA_ENV, "").strip().lower() in _OFF:
        return ()
    current = os.environ.get("XLA_FLAGS", "")
    names = {tok.split("=", 1)[0] for tok in current.split()}
    added = tuple(f for f in CPU_FLAGS if f.split("=", 1)[0] not in names)
    if added:
        os.environ["XLA_FLAGS"] = " ".join([current.strip(), *added]).strip()
    return added
