"""Time to first answer: the persistent compilation cache's settings, and a command line that answers --help
and --version without importing JAX."""

import os
import subprocess
import sys

import jax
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
    assert xla.apply_xla_defaults() == () and os.environ["XLA_FLAGS"] == "--xla_cpu_use_fusion_emitters=true"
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
    assert out.stdout.split() == ["--xla_cpu_use_fusion_emitters=false"]


def test_unwritable_cache_directory_is_skipped(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert cache.enable_compilation_cache(blocker / "cache") is None


@pytest.mark.parametrize("argv, expect", [(["--help"], "critical-speed"), (["--version"], "jaxrail 0.")])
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


def test_exported_call_reuses_the_stored_program(tmp_path):
    import jax.numpy as jnp

    traced = []

    def f(x, y):
        traced.append(1)
        return (jnp.sin(x) * y, jnp.sum(y))

    before = jax.config.values["jax_compilation_cache_dir"]
    try:
        jax.config.update("jax_compilation_cache_dir", str(tmp_path))
        x, y = jnp.float64(0.5), jnp.arange(3.0)
        first = cache.exported_call("test_program", f, x, y)
        stored = list((tmp_path / "exported").glob("test_program-*.jaxexport"))
        assert len(stored) == 1 and len(traced) == 1
        again = cache.exported_call("test_program", f, x, y)  # read back: not traced again
        assert len(traced) == 1
        assert all(float(jnp.max(jnp.abs(a - b))) == 0.0 for a, b in zip(first, again))
        cache.exported_call("test_program", f, x, jnp.arange(4.0))  # other shapes: another program
        assert len(list((tmp_path / "exported").glob("test_program-*"))) == 2
        stored[0].write_bytes(b"not a program")  # unreadable: exported again, same answer
        fixed = cache.exported_call("test_program", f, x, y)
        assert float(fixed[1]) == 3.0 and stored[0].read_bytes() != b"not a program"
        jax.config.update("jax_compilation_cache_dir", None)  # no cache: plain jit
        assert float(cache.exported_call("test_program", f, x, y)[1]) == 3.0
    finally:
        jax.config.update("jax_compilation_cache_dir", before)


def test_a_repeated_command_does_not_trace_the_solver_again(tmp_path):
    code = (
        "import contextlib, io, jaxrail.analysis.critical_speed as cs\n"
        "calls = []\n"
        "inner = cs._critical_u\n"
        "cs._critical_u = lambda p: calls.append(1) or inner(p)\n"
        "from jaxrail.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['critical-speed', '--example', 'two_axle'])\n"
        "print('TRACED', len(calls))\n"
    )
    env = {**os.environ, "JAXRAIL_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
            for _ in range(2)]
    assert runs[0].split()[-1] != "0" and runs[1].split()[-1] == "0", runs
    assert list((tmp_path / "exported").glob("critical_speed_report-*.jaxexport"))
