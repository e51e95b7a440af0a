import gc

import jaxrail  # noqa: F401  (first: its XLA flags and cache settings apply before JAX's backend starts)
import jax
import pytest

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_dtype_promotion", "strict")


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop the in-memory compiled programs after each test module, so that the suite's memory stays flat; a later
    module that needs one again reads it from JAX's persistent compilation cache on disk instead of compiling."""
    yield
    jax.clear_caches()
    gc.collect()
