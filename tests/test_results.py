"""The one result enumeration RESULT: integer codes inside jit, vmap and int8 arrays, words from one function, and the
old names (RESULTS, STATUS, SimulationResult) as deprecated aliases. Compiles nothing but two tiny programs."""

import json
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.core.results import RESULT, result_name, results_summary

_CODES = {"ok": 0, "stable": 1, "unstable_at_low_speed": 2, "failed": 3, "nonfinite": 4, "derailed": 5, "nadal": 6,
          "error": 7, "returned": 8, "incomplete": 9, "unresolved": 10}


def test_codes_keep_their_values_and_are_integers():
    assert {r.name: r.value for r in RESULT} == _CODES
    assert jr.RESULT is RESULT and jr.result_name is result_name
    assert all(isinstance(r, int) for r in RESULT)
    assert json.dumps({"result": RESULT.failed}) == '{"result": 3}' and str(RESULT.nadal) == "6"


def test_codes_inside_jit_vmap_and_int8_arrays():
    bad = jnp.array([False, True, False])

    def code(b):
        return jnp.where(b, RESULT.failed, RESULT.ok)

    plain = jnp.where(bad, 3, 0)
    for out in (jax.jit(code)(bad), jax.vmap(code)(bad)):
        assert out.dtype == plain.dtype and out.weak_type == plain.weak_type  # exactly what plain ints give
        np.testing.assert_array_equal(out, [0, 3, 0])
        assert bool(jnp.all((out == RESULT.failed) == bad))
    status = np.full(3, RESULT.ok, np.int8)
    status[1] = RESULT.error
    assert status.dtype == np.int8 and list(status) == [RESULT.ok, RESULT.error, RESULT.ok]
    assert jnp.asarray(code(bad)).astype(jnp.int8).dtype == jnp.int8


def test_words_come_from_one_function():
    assert result_name(RESULT.nadal) == "Nadal Y/Q limit exceeded" and result_name(np.int8(4)) == "non-finite"
    assert result_name(np.array([[0, 5], [3, 42]])) == [["ok", "derailed"], ["failed", "unknown code 42"]]
    assert RESULT.names == {int(r): result_name(r) for r in RESULT}
    words = [result_name(r, context="critical_speed") for r in RESULT]
    assert words[:4] == ["crossing", "stable at every speed", "unstable at vanishing speed", "failed"]
    assert words[4:] == [result_name(r) for r in list(RESULT)[4:]]  # other codes keep their general words
    assert results_summary(np.array([0, 0, 2]), context="critical_speed") == "2 crossing, 1 unstable at vanishing speed"
    assert results_summary(np.array([6, 0, 0])) == "2 ok, 1 Nadal Y/Q limit exceeded"
    with pytest.raises(ValueError, match="unknown context"):
        result_name(0, context="simulation")
    # no other module of the package keeps its own code -> words table
    root = pathlib.Path(jr.__file__).parent
    owners = [p.relative_to(root).as_posix() for p in root.rglob("*.py") if '"unstable at vanishing speed"' in p.read_text()]
    assert owners == ["core/results.py"], owners


@pytest.mark.parametrize("module, name, values", [
    ("jaxrail", "RESULTS", {"crossing": 0, "stable": 1, "unstable_at_low_speed": 2, "failed": 3}),
    ("jaxrail.analysis.critical_speed", "RESULTS", {"crossing": 0, "stable": 1, "unstable_at_low_speed": 2,
                                                    "failed": 3}),
    ("jaxrail", "STATUS", {"ok": 0, "nan": 4, "failed": 3, "error": 7}),
    ("jaxrail.studies.result", "STATUS", {"ok": 0, "nan": 4, "failed": 3, "error": 7}),
    ("jaxrail", "SimulationResult", {"OK": 0, "DERAILED": 5, "NADAL": 6, "SOLVER_FAILED": 3, "NONFINITE": 4}),
    ("jaxrail.analysis.simulation", "SimulationResult", {"OK": 0, "DERAILED": 5, "NADAL": 6, "SOLVER_FAILED": 3,
                                                         "NONFINITE": 4}),
])
def test_old_names_are_deprecated_aliases_with_their_values(module, name, values):
    import importlib

    mod = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=rf"{module}\.{name} is deprecated; use jaxrail\.RESULT") as record:
        old = getattr(mod, name)
    assert record[0].filename == __file__  # the warning points at the caller
    assert {k: getattr(old, k) for k in values} == values
    assert name not in getattr(mod, "__all__", ()) and name not in dir(jr)


def test_a_missing_name_still_raises_attribute_error():
    import jaxrail.analysis.critical_speed as cs

    with pytest.raises(AttributeError, match="no attribute 'NOT_A_NAME'"):
        cs.NOT_A_NAME  # noqa: B018
