"""The one validation helper of jaxrail: concrete-value checks that raise a ``ValueError`` saying what to fix.

Checks run only on concrete values. Inside ``jit``/``vmap``/``grad`` the leaves are tracers and the check is
skipped: the numerical routines then mark bad points with NaN and a result code (:mod:`jaxrail.core.results`)
instead, so a sweep keeps its good points.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

__all__ = ["is_concrete", "host", "as_array", "as_float", "require", "require_elastic"]


def is_concrete(*xs) -> bool:
    """True when none of the leaves of ``xs`` is a JAX tracer (so their values can be inspected)."""
    return not any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(xs))


def host(tree):
    """The JAX arrays of ``tree`` as NumPy arrays when none is traced (comparisons on them then compile no
    program), else ``tree`` unchanged. Example: ``require(host(mass) > 0, "mass must be > 0 [kg]")``."""
    if not is_concrete(tree):
        return tree
    return jax.tree_util.tree_map(lambda x: np.asarray(x) if isinstance(x, jax.Array) else x, tree)


def as_array(x):
    """Convert to a float JAX array (float64 when x64 is on), keeping tracers as they are."""
    return jnp.asarray(x, dtype=float)


def as_float(*xs):
    """Convert the inputs to JAX arrays of one common floating dtype (float64 when x64 is on, else float32)."""
    dtype = jnp.result_type(*[jnp.asarray(x) for x in xs], float)
    if not jnp.issubdtype(dtype, jnp.floating):
        dtype = jnp.result_type(float)
    out = tuple(jnp.asarray(x, dtype=dtype) for x in xs)
    return out[0] if len(out) == 1 else out


def _show(value) -> str:
    v = np.asarray(value)
    return str(v) if v.size <= 8 else f"{v.ravel()[:8]}..."


def require(condition, message: str, *, got=None) -> None:
    """Raise ``ValueError(message)`` unless ``condition`` holds everywhere (concrete values only).

    ``got``: the offending value, appended to the message as ``(got ...)``. Skipped when ``condition`` (or ``got``)
    is traced. Example: ``require(mass > 0, "body_mass must be > 0 [kg]", got=mass)``.
    """
    if not is_concrete(condition):
        return
    if not bool(np.all(np.asarray(condition))):
        if got is not None and is_concrete(got):
            message = f"{message} (got {_show(got)})"
        raise ValueError(message)


def require_elastic(young_modulus, poisson) -> None:
    """Young's modulus ``E > 0`` [Pa] and Poisson's ratio ``0 <= nu <= 0.5``."""
    E, nu = jnp.asarray(young_modulus), jnp.asarray(poisson)
    require(E > 0, "young_modulus E must be > 0 (Pa)", got=E)
    require((nu >= 0) & (nu <= 0.5), "poisson ratio nu must lie in [0, 0.5]", got=nu)
