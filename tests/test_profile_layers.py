"""profiles/ sits below geometry/: no module of jaxrail.profiles imports from jaxrail.geometry (or above it).

The contact geometry is computed from profiles, so the profiles cannot use it: ``jr.load_vehicle``, which needs
both, lives in ``jaxrail/geometry/vehicle_files.py``. Every import of every module (function-level ones included)
is read with ``ast``.
"""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1] / "jaxrail"
# what profiles/ may import: the ground floor and itself
ALLOWED = ("jaxrail.core", "jaxrail.vehicle", "jaxrail.profiles")


def _targets(path: pathlib.Path):
    """Absolute names of the jaxrail modules (or packages) that ``path`` imports."""
    package = "jaxrail.profiles" if path.name == "__init__.py" else "jaxrail.profiles"
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.split(".")[0] == "jaxrail")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] == "jaxrail":
                if target == "jaxrail":  # `from .. import geometry`: the names are the modules
                    yield from (f"jaxrail.{a.name}" for a in node.names)
                else:
                    yield target


MODULES = sorted((ROOT / "profiles").glob("*.py"))


def test_there_are_profile_modules():
    assert len(MODULES) > 5


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.name)
def test_profiles_import_nothing_from_geometry(path):
    bad = sorted({t for t in _targets(path) if not t.startswith(ALLOWED)})
    assert not bad, f"jaxrail/profiles/{path.name} imports {bad}: profiles/ may use only core/, vehicle/ and itself"


def test_the_check_sees_a_relative_import_upward(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from ..geometry.factory import vehicle_with_profiles\n    from .. import geometry\n")
    assert set(_targets(bad)) == {"jaxrail.geometry.factory", "jaxrail.geometry"}


def test_load_vehicle_is_still_the_public_name():
    import jaxrail as jr
    from jaxrail.geometry import vehicle_files

    assert jr.load_vehicle is vehicle_files.load_vehicle
