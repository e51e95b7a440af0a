import ctypes
import ctypes.util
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
    _trim_heap()


@pytest.fixture(autouse=True)
def _trim_after_each_test():
    """The same heap trim after every test: compilation's temporary memory goes back to the system at once."""
    yield
    _trim_heap()


def _trim_heap():
    """Give the heap pages freed by the dropped programs back to the system (glibc keeps them otherwise, so a test
    worker's memory would only grow); nothing where the C library has no ``malloc_trim``."""
    trim = getattr(_LIBC, "malloc_trim", None)
    if trim is not None:
        trim(0)


try:
    _LIBC = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
except OSError:  # not glibc (macOS, Windows): nothing to trim
    _LIBC = None
