import ctypes
import ctypes.util
import gc
import os

import jaxrail  # noqa: F401  (first: its XLA flags, float64 and cache settings apply before JAX's backend starts)
import jax
import pytest

jax.config.update("jax_numpy_dtype_promotion", "strict")

# the test files that take longest (about 5-150 s each on the 2-core machine), ranked by the sum of their times on an
# empty and on a warm compilation cache (test_limit_cycles.py first: the README's continuation block then reads its
# compiled program instead of compiling it at the same time on the other worker): the two workers take whole files
# in collection order (pyproject.toml: --dist loadfile --no-loadscope-reorder), so these start first and the many
# short files fill in at the end, instead of a worker finishing alone on a long file
_LONG_FIRST = (
    "test_limit_cycles.py", "test_planted_errors.py", "test_readme.py", "test_second_order.py",
    "test_structured_critical_speed.py", "test_model_contract.py", "test_readme_commands.py",
    "test_suspension_notebook.py", "test_design.py", "test_conicity.py", "test_simulate.py",
    "test_stability_notebook.py", "test_cli_nonlinear.py", "test_cli_suspension.py", "test_sweep.py",
    "test_nonlinear_hunting_notebook.py", "test_first_order.py",
    "test_geometry.py", "test_suspended.py", "test_startup.py", "test_study_cli.py", "test_readme_tables.py",
    "test_model_gaps.py", "test_geometry_notebook.py", "test_critical_speed.py", "test_bogie.py",
    "test_suspension_design.py", "test_vehicle_files.py", "test_creep_gaps.py", "test_contact_source.py",
    "test_contact_arm.py", "test_plot.py",
)


def pytest_collection_modifyitems(config, items):
    """Order the test files longest first (:data:`_LONG_FIRST`); the tests of a file keep their order."""
    rank = {name: i for i, name in enumerate(_LONG_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


# resident memory [bytes] above which a test worker drops its compiled programs between two tests of a module:
# a loaded CPU program of the contact solver or a vehicle model takes 0.1-0.3 GB, so a module that builds many keeps
# growing until its end; with two workers, the suite then stays under 3 GB in all
_WORKER_BUDGET = 1.2e9


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop the in-memory compiled programs after each test module, so that the suite's memory stays flat; a later
    module that needs one again reads it from JAX's persistent compilation cache on disk instead of compiling."""
    yield
    _release()


@pytest.fixture(autouse=True)
def _trim_after_each_test():
    """The same heap trim after every test: compilation's temporary memory goes back to the system at once. A
    worker above :data:`_WORKER_BUDGET` also drops its compiled programs (the module's later tests reload them from
    the persistent cache)."""
    yield
    _trim_heap()
    if _resident_bytes() > _WORKER_BUDGET:
        _release()


def _release():
    jax.clear_caches()
    gc.collect()
    _trim_heap()


def _resident_bytes():
    """This process's resident memory [bytes] (Linux ``/proc``; 0 elsewhere, where nothing extra is released)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return 0


def _trim_heap():
    """Give the heap pages freed by the dropped programs back to the system (glibc keeps them otherwise, so a test
    worker's memory would only grow); nothing where the C library has no ``malloc_trim``."""
    trim = getattr(_LIBC, "malloc_trim", None)
    if trim is not None:
        trim(0)


_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096

try:
    _LIBC = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
except OSError:  # not glibc (macOS, Windows): nothing to trim
    _LIBC = None
