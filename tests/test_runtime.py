"""jaxrail.core.runtime: one module for float64, the XLA flags, the compilation cache and the stored programs, and
the two private APIs of other packages it needs, each checked here so that an upgrade that removes one fails loudly.
Traces a few tiny programs; compiles one."""

import os
import subprocess
import sys

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.core import runtime


def test_one_module_under_its_old_names():
    from jaxrail.core import cache, xla

    assert cache is runtime and xla is runtime and jr.core.cache is runtime
    for name in ("setup", "apply_xla_defaults", "enable_x64", "enable_compilation_cache", "cache_dir", "stored_jit",
                 "checks_as_nan", "CPU_FLAGS", "CACHE_ENV", "XLA_ENV"):
        assert hasattr(runtime, name), name
    assert jax.config.jax_enable_x64  # import jaxrail switched JAX to float64
    assert jnp.asarray(1.0).dtype == jnp.float64


def test_the_private_apis_jaxrail_uses_are_there():
    """If this fails, JAX or equinox no longer has an internal API that jaxrail relies on: update
    jaxrail/core/runtime.py (section "Private APIs") before upgrading. jaxrail keeps working without it, but stored
    outputs lose their weak types, or simulations are traced and compiled again in every process."""
    missing = [name for name, there in runtime.private_apis().items() if not there]
    assert not missing, f"private API gone: {missing}; see jaxrail/core/runtime.py, section 'Private APIs'"


def test_stored_outputs_get_their_weak_type_back():
    x = jnp.asarray(np.float64(0.5))
    assert not x.weak_type
    weak = runtime._weakly_typed(x)
    assert weak.weak_type and weak.dtype == x.dtype and float(weak) == 0.5
    assert jax.jit(runtime._weakly_typed)(x).weak_type  # also inside a trace (where stored programs use it)


def _callbacks(jaxpr) -> int:
    return str(jaxpr).count("callback")


def test_checks_as_nan_removes_the_host_callbacks_of_equinox_checks():
    def checked(x):
        return eqx.error_if(x, x > 1.0, "x too large")

    # equinox keeps the trace of a check per shape whatever the mode: each mode gets its own shape here
    mode = runtime._equinox_check_mode()
    assert _callbacks(jax.make_jaxpr(checked)(0.5)) > 0  # the default mode: a host callback that raises
    with runtime.checks_as_nan():
        assert runtime._equinox_check_mode() == "nan"
        x = jnp.array([0.5, 0.25, 0.125])
        assert _callbacks(jax.make_jaxpr(checked)(x)) == 0
        f = jax.jit(checked)
        assert np.all(np.asarray(f(x)) == x) and np.isnan(np.asarray(f(2 * x + 1))).all()  # a check that fires: NaN
        key = runtime._trace_settings()
    assert runtime._equinox_check_mode() == mode  # restored
    assert key != runtime._trace_settings()  # the check mode is part of a stored program's key


def test_a_solve_with_a_traced_end_time_traces_without_callbacks():
    """What simulate and ensemble rely on: diffrax's checks of SaveAt(ts) and dt0 leave no host callback, so that
    the solve's program can be stored and cached. In a fresh process: equinox keeps one trace of each check per
    shape whatever the mode, and other tests of this worker may have traced diffrax's scalar dt0 check already."""
    code = """
import jaxrail, jax, jax.numpy as jnp, diffrax as dfx
from jaxrail.core import runtime

def solve(t1, n):
    ts = jnp.linspace(0.0, t1, n)
    sol = dfx.diffeqsolve(dfx.ODETerm(lambda t, y, a: -y), dfx.Tsit5(), 0.0, t1, 1e-2, jnp.ones(2),
                          saveat=dfx.SaveAt(ts=ts), stepsize_controller=dfx.PIDController(rtol=1e-6, atol=1e-9),
                          throw=False)
    return sol.ys

with runtime.checks_as_nan():
    inside = str(jax.make_jaxpr(solve, static_argnums=1)(1.0, 7)).count("callback")
outside = str(jax.make_jaxpr(solve, static_argnums=1)(1.0, 5)).count("callback")
print("CALLBACKS", inside, outside)
"""
    env = {**os.environ, "JAXRAIL_CACHE_DIR": "off"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    inside, outside = map(int, out.stdout.split()[-2:])
    assert inside == 0 and outside > 0, out.stdout


@pytest.mark.parametrize("value", ["", "  "])
def test_cache_dir_default_when_unset(monkeypatch, tmp_path, value):
    monkeypatch.setenv("JAXRAIL_CACHE_DIR", value)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert runtime.cache_dir() == tmp_path / "jaxrail" / "jax" == runtime.default_cache_dir()
