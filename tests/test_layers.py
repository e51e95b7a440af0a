"""The package's layers import downward only, and no module imports itself in a cycle.

Every import of every module under ``jaxrail/`` is read with ``ast`` (function-level imports included) and mapped to
its layer, from the ground floor up:

0. ``core`` (the kit), ``vehicle`` (the vehicle and the formulas shared by the levels)
1. ``contact``, ``profiles``, ``geometry``, ``track``, ``examples`` (built-in vehicles)
2. ``models`` (the dimensionless mapping, the linear and nonlinear models)
3. ``analysis`` (critical speeds, linearization, simulation, bifurcation)
4. ``studies`` (named parameters, sweeps, design)
5. ``plot``, ``cli`` (the command-line package), ``__main__`` (the user's side)

The package ``__init__`` (the public API) sits above all of them.
"""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1] / "jaxrail"
LAYERS = {
    "core": 0, "vehicle": 0,
    "contact": 1, "profiles": 1, "geometry": 1, "track": 1, "examples": 1,
    "models": 2,
    "analysis": 3,
    "studies": 4,
    "plot": 5, "cli": 5, "__main__": 5,
}


def _module(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: pathlib.Path):
    """Absolute names of the jaxrail modules imported anywhere in ``path``."""
    mod = _module(path)
    package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "jaxrail"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "jaxrail":
                continue
            for a in node.names:  # `from . import contact` imports the submodule jaxrail.contact, not jaxrail
                sub = target + "." + a.name
                path = ROOT.parent / sub.replace(".", "/")
                if path.with_suffix(".py").exists() or (path / "__init__.py").exists():
                    out.add(sub)
                else:
                    out.add(target)
    return out


def _layer(name: str):
    parts = name.split(".")
    if len(parts) == 1:
        return None  # the package itself: the public API
    return LAYERS[parts[1]]


MODULES = {_module(p): p for p in sorted(ROOT.rglob("*.py"))}


def test_every_module_has_a_layer():
    unknown = sorted(m for m in MODULES if m != "jaxrail" and m.split(".")[1] not in LAYERS)
    assert not unknown, f"modules outside the layer table: {unknown}"


@pytest.mark.parametrize("name", sorted(m for m in MODULES if m != "jaxrail"))
def test_imports_go_downward(name):
    mine = _layer(name)
    bad = []
    for target in _imports(MODULES[name]):
        theirs = _layer(target)
        if theirs is None or theirs > mine:
            bad.append(f"{target} (layer {theirs})")
    assert not bad, f"{name} (layer {mine}) imports upward: {bad}"


def test_no_import_cycles():
    graph = {m: {t for t in _imports(p) if t in MODULES and t != m} for m, p in MODULES.items()}
    # a subpackage's __init__ re-exporting its own modules is not a cycle of the modules themselves
    graph = {m: {t for t in ts if not (t != "jaxrail" and m.startswith(t + "."))} for m, ts in graph.items()}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = 1
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, f"import cycles: {cycles}"


MODEL_CLASSES = ("FirstOrderModel", "SuspendedModel", "BogieModel", "SecondOrderModel")
MODELS = ROOT / "models"


def test_each_model_class_in_its_own_module_on_the_shared_layer():
    """The four wheel-rail models derive from one base class, each defined in a module of its own."""
    import jaxrail as jr

    modules = {}
    for name in MODEL_CLASSES:
        cls = getattr(jr, name)
        assert issubclass(cls, jr.AbstractWheelRailModel), name
        modules[name] = cls.__module__
    assert len(set(modules.values())) == len(MODEL_CLASSES), modules
    assert all(m.startswith("jaxrail.models.") for m in modules.values()), modules


def _sibling_aliases(tree):
    """Names under which a module imports its sibling modules of ``models/`` (``from . import wheel_rail as wr``)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None:
            out |= {a.asname or a.name for a in node.names}
    return out


@pytest.mark.parametrize("path", sorted(MODELS.glob("*.py")), ids=lambda p: p.name)
def test_no_model_module_uses_a_siblings_private_names(path):
    tree = ast.parse(path.read_text(), str(path))
    aliases = _sibling_aliases(tree)
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            bad += [f"from .{node.module} import {a.name}" for a in node.names if a.name.startswith("_")]
        elif (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
              and node.attr.startswith("_")):
            bad.append(f"{node.value.id}.{node.attr}")
    assert not bad, f"{path.name} uses private names of its siblings: {bad}"


@pytest.mark.parametrize("path", sorted(MODELS.glob("*.py")), ids=lambda p: p.name)
def test_no_model_builds_another_model(path):
    """No model constructs another (to validate options or to compute); the one exception is the thin
    constructor that turns ``SuspendedModel(bogie_vehicle)`` into a ``BogieModel``."""
    tree = ast.parse(path.read_text(), str(path))
    bad = []
    for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
        for node in ast.walk(cls):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in MODEL_CLASSES
                    and node.func.id != cls.name and not (cls.name == "_ByVehicle" and node.func.id == "BogieModel")):
                bad.append(f"{cls.name} calls {node.func.id}(...)")
    assert not bad, f"{path.name}: {bad}"


def test_suspended_model_does_not_branch_on_the_vehicle_type():
    tree = ast.parse((MODELS / "suspended.py").read_text())
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "SuspendedModel"]
    branches = [ast.unparse(n) for n in ast.walk(cls) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
                and n.func.id == "isinstance" and "Bogie" in ast.unparse(n)]
    assert not branches, branches


@pytest.mark.parametrize("name", sorted(m for m in MODULES if m.startswith("jaxrail.profiles")))
def test_profiles_import_nothing_from_geometry(name):
    """profiles/ sits below geometry/ on its floor: the contact geometry is computed from profiles, so the profiles
    cannot use it (``jr.load_vehicle``, which needs both, lives in ``jaxrail/geometry/vehicle_files.py``)."""
    bad = sorted(t for t in _imports(MODULES[name]) if not t.startswith(("jaxrail.core", "jaxrail.vehicle",
                                                                          "jaxrail.profiles")))
    assert not bad, f"{name} imports {bad}: profiles/ may use only core/, vehicle/ and itself"


def test_load_vehicle_is_the_geometry_floors():
    import jaxrail as jr
    from jaxrail.geometry import vehicle_files

    assert jr.load_vehicle is vehicle_files.load_vehicle
