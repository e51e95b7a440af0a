"""Time to first answer: the persistent compilation cache's settings, and a command line that answers --help
and --version without importing JAX."""

import os
import subprocess
import sys

import equinox as eqx
import jax
import jax.numpy as jnp
import pytest

from jaxrail.core import cache


def test_cache_directory_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("JAXRAIL_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "jaxrail" / "jax"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache.cache_dir().parts[-3:] == (".cache", "jaxrail", "jax")
    monkeypatch.setenv("JAXRAIL_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert cache.cache_dir() == tmp_path / "elsewhere"
    for off in ("0", "off", "OFF", "false", "no", "none"):
        monkeypatch.setenv("JAXRAIL_CACHE_DIR", off)
        assert cache.cache_dir() is None
        assert cache.enable_compilation_cache() is None


def test_enable_sets_jax_to_cache_every_program(monkeypatch, tmp_path):
    keys = ("jax_compilation_cache_dir", "jax_persistent_cache_min_compile_time_secs",
            "jax_persistent_cache_min_entry_size_bytes")
    before = {k: jax.config.values[k] for k in keys}
    try:
        assert cache.enable_compilation_cache(tmp_path / "c") == str(tmp_path / "c")
        assert (tmp_path / "c").is_dir()
        assert jax.config.values["jax_compilation_cache_dir"] == str(tmp_path / "c")
        assert jax.config.values["jax_persistent_cache_min_compile_time_secs"] == 0.0
        assert jax.config.values["jax_persistent_cache_min_entry_size_bytes"] == -1
        # a directory already given to JAX is kept when JAXRAIL_CACHE_DIR is not set
        monkeypatch.delenv("JAXRAIL_CACHE_DIR", raising=False)
        assert cache.enable_compilation_cache() == str(tmp_path / "c")
    finally:
        for k, v in before.items():
            jax.config.update(k, v)


def test_xla_flags_added_unless_set_or_turned_off(monkeypatch):
    from jaxrail.core import xla

    monkeypatch.delenv("JAXRAIL_XLA_DEFAULTS", raising=False)
    monkeypatch.setenv("XLA_FLAGS", "--xla_force_host_platform_device_count=4")
    assert xla.apply_xla_defaults() == xla.CPU_FLAGS
    assert os.environ["XLA_FLAGS"].split() == ["--xla_force_host_platform_device_count=4", *xla.CPU_FLAGS]
    assert xla.apply_xla_defaults() == ()  # idempotent
    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_use_fusion_emitters=true")  # the user's own setting is kept
    assert xla.apply_xla_defaults() == xla.CPU_FLAGS[1:]
    assert os.environ["XLA_FLAGS"].split() == ["--xla_cpu_use_fusion_emitters=true", *xla.CPU_FLAGS[1:]]
    monkeypatch.delenv("XLA_FLAGS")
    for off in ("off", "0", "NO"):
        monkeypatch.setenv("JAXRAIL_XLA_DEFAULTS", off)
        assert xla.apply_xla_defaults() == () and "XLA_FLAGS" not in os.environ


def test_import_jaxrail_sets_the_xla_flags_before_the_backend_starts():
    code = ("import os, jaxrail, jax.numpy as jnp\n"
            "jnp.ones(2).sum().block_until_ready()\n"
            "print(os.environ['XLA_FLAGS'])\n")
    env = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "JAXRAIL_XLA_DEFAULTS")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["--xla_cpu_use_fusion_emitters=false",
                                  "--xla_cpu_enable_concurrency_optimized_scheduler=false"]


def test_unwritable_cache_directory_is_skipped(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert cache.enable_compilation_cache(blocker / "cache") is None


@pytest.mark.parametrize("argv, expect", [(["--help"], "critical-speed"), (["--version"], "jaxrail 0."),
                                          (["simulate", "--help"], "--model NAME")])
def test_help_and_version_do_not_import_jax(argv, expect):
    code = (
        "import sys, _jaxrail_cli\n"
        "try:\n"
        f"    _jaxrail_cli.main({argv!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        "print('JAX_IMPORTED' if 'jax' in sys.modules else 'NO_JAX')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert expect in out
    assert out.strip().endswith("NO_JAX")


def test_entry_point_runs_a_command(tmp_path):
    proc = subprocess.run([sys.executable, "-c", "import sys, _jaxrail_cli; sys.exit(_jaxrail_cli.main())",
                           "critical-speed", "--example", "two_axle", "--json"],
                          capture_output=True, text=True, cwd=tmp_path,
                          env={**os.environ, "JAXRAIL_CACHE_DIR": str(tmp_path / "cache")})
    assert proc.returncode == 0, proc.stderr
    assert '"km_per_h"' in proc.stdout
    assert any((tmp_path / "cache").iterdir())  # the run filled the cache


def test_python_m_jaxrail_runs_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "jaxrail", "--version"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("jaxrail 0.")


class _Labelled(eqx.Module):
    value: jax.Array
    label: str = eqx.field(static=True)


_TRACES = []


def _program(x, n, *, scale):
    _TRACES.append(1)
    return {"y": jnp.sin(x) * scale, "sum": _Labelled(jnp.sum(x) * n, "sum"), "n": n, "weak": jnp.asarray(0.5) * n}


@pytest.fixture
def stored_dir(tmp_path, monkeypatch):
    """A fresh cache directory, and this test module among those whose functions may be stored (its sources are
    not in the key: fine for a test that writes its own directory)."""
    before = jax.config.values["jax_compilation_cache_dir"]
    monkeypatch.setattr(cache, "_STORABLE_MODULES", cache._STORABLE_MODULES | {__name__.split(".")[0]})
    jax.config.update("jax_compilation_cache_dir", str(tmp_path))
    _TRACES.clear()
    yield tmp_path / "exported"
    jax.config.update("jax_compilation_cache_dir", before)


def test_stored_jit_reads_the_program_back_instead_of_tracing(stored_dir):
    x = jnp.linspace(0.0, 1.0, 5)
    first = cache.stored_jit(_program)(x, 3, scale=2.0)
    assert len(_TRACES) == 1 and len(list(stored_dir.glob("_program-*.jaxfn"))) == 1
    again = cache.stored_jit(_program)(x, 3, scale=2.0)  # a new wrapper, as in a later process: read, not traced
    assert len(_TRACES) == 1
    assert again["n"] == 3 and again["sum"].label == "sum"  # static outputs and the output structure come back
    assert jax.tree_util.tree_structure(again) == jax.tree_util.tree_structure(first)
    assert all(bool(jnp.all(a == b)) for a, b in zip(jax.tree_util.tree_leaves(first), jax.tree_util.tree_leaves(again)))
    plain = eqx.filter_jit(_program)(x, 3, scale=2.0)  # the same values and weak types as filter_jit's program
    assert all(bool(jnp.all(a == b)) and getattr(a, "weak_type", None) == getattr(b, "weak_type", None)
               for a, b in zip(jax.tree_util.tree_leaves(plain), jax.tree_util.tree_leaves(again)))
    assert again["weak"].weak_type and not again["y"].weak_type
    f = cache.stored_jit(_program)
    f(jnp.linspace(0.0, 1.0, 6), 3, scale=2.0)  # another shape
    f(x, 4, scale=2.0)  # another static argument
    assert len(list(stored_dir.glob("_program-*.jaxfn"))) == 3


def test_stored_jit_leaves_transformations_and_user_functions_to_filter_jit(stored_dir):
    f = cache.stored_jit(_program)
    x = jnp.linspace(0.0, 1.0, 5)
    g = jax.grad(lambda x: f(x, 3, scale=2.0)["y"].sum())(x)  # inside grad: traced as usual, exact derivative
    assert float(jnp.max(jnp.abs(g - 2.0 * jnp.cos(x)))) < 1e-15
    assert jnp.allclose(jax.vmap(lambda v: f(v, 1, scale=1.0)["y"])(x[:, None])[:, 0], jnp.sin(x))
    assert not stored_dir.exists() or not list(stored_dir.iterdir())

    def local(x):  # a function pickle cannot name: never stored
        return x + 1.0

    h = cache.stored_jit(lambda x, fn: fn(x))
    assert float(h(jnp.float64(1.0), local)) == 2.0
    assert not stored_dir.exists() or not list(stored_dir.iterdir())


def test_stored_jit_recovers_from_unreadable_files_and_runs_without_a_cache(stored_dir):
    x = jnp.linspace(0.0, 1.0, 5)
    cache.stored_jit(_program)(x, 3, scale=2.0)
    (path,) = stored_dir.glob("_program-*.jaxfn")
    path.write_bytes(b"not a program")  # unreadable: traced and written again, same answer
    out = cache.stored_jit(_program)(x, 3, scale=2.0)
    assert len(_TRACES) == 2 and float(out["sum"].value) == 7.5 and path.read_bytes() != b"not a program"
    jax.config.update("jax_compilation_cache_dir", None)  # no cache: plain filter_jit, nothing written
    path.unlink()
    assert float(cache.stored_jit(_program)(x, 3, scale=2.0)["sum"].value) == 7.5
    assert not list(stored_dir.iterdir())


def test_a_repeated_command_does_not_trace_the_solver_again(tmp_path):
    code = (
        "import contextlib, io, jaxrail as jr, jaxrail.analysis.critical_speed as cs\n"
        "from jaxrail.models.first_order import FirstOrderModel\n"
        "calls, fields = [], []\n"
        "inner, field = cs._critical_u, FirstOrderModel.vector_field\n"
        "cs._critical_u = lambda p: calls.append(1) or inner(p)\n"
        "FirstOrderModel.vector_field = lambda *a: fields.append(1) or field(*a)\n"
        "from jaxrail.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['critical-speed', '--example', 'two_axle'])\n"
        "sol = jr.simulate(jr.FirstOrderModel(jr.examples.two_axle()), 60.0, 0.5, 0.003)\n"
        "print('TRACED', len(calls), len(fields), repr(float(sol.amplitude)))\n"
    )
    env = {**os.environ, "JAXRAIL_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
            .split() for _ in range(2)]
    assert runs[0][-3] != "0" and runs[0][-2] != "0", runs  # the first process traces the solvers ...
    assert runs[1][-3:-1] == ["0", "0"], runs  # ... the second reads them back
    assert runs[0][-1] == runs[1][-1]  # and gets the same amplitude, to the last digit
    assert list((tmp_path / "exported").glob("critical_speed_report-*.jaxfn")) and list((tmp_path / "exported").glob("_solve-*"))
