"""The package imports downward only: each module's imports of sphillway modules go to its
own layer or a lower one (read from the source with ast, so a new upward import fails here
before it makes a cycle)."""
import ast
from pathlib import Path

import sphillway

#: low to high; a unit is a top-level module or sub-package of sphillway
LAYERS = [
    {"core"},
    {"physics", "boundaries"},
    {"solver", "geometry", "gauges", "io"},
    {"backends", "parallel"},
    {"cases"},
    {"analysis"},
    {"run", "outputs"},
    {"simulation"},
    {"tools"},
    {"sweeps"},
    {"cli", "__init__"},
]
#: the only modules at the package root (issue 30): everything else lives in a package
ROOT_MODULES = {"__init__", "cli", "simulation"}
LAYER = {unit: k for k, units in enumerate(LAYERS) for unit in units}
ROOT = Path(sphillway.__file__).parent


def _imports(path: Path):
    """(importing unit, imported unit, line) for the relative imports of one file."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    package = parts[:-1]
    me = parts[0] if parts[0] != "__init__" else "__init__"
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom) or node.level == 0:
            continue
        base = package[:len(package) - (node.level - 1)]
        if node.module:
            target = base + node.module.split(".")
            yield me, target[0] if target else "__init__", node.lineno
        else:  # from .. import name: each name is a module of that package
            for alias in node.names:
                target = base + [alias.name]
                yield me, target[0], node.lineno


def test_every_unit_has_a_layer():
    units = {p.stem if p.is_file() else p.name for p in ROOT.iterdir()
             if (p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists()))}
    assert units - set(LAYER) == set(), "give these a layer in LAYERS"


def test_the_package_root_holds_only_the_entry_points():
    modules = {p.stem for p in ROOT.glob("*.py")}
    assert modules == ROOT_MODULES, f"move {sorted(modules - ROOT_MODULES)} into a package of LAYERS"


def test_imports_go_downward_only():
    upward = []
    for path in sorted(ROOT.rglob("*.py")):
        for me, target, line in _imports(path):
            if target != me and LAYER[target] > LAYER[me]:
                upward.append(f"{path.relative_to(ROOT)}:{line} {me} (layer {LAYER[me]}) imports {target} "
                              f"(layer {LAYER[target]})")
    assert not upward, "\n".join(upward)


def test_no_private_name_is_imported_from_another_module():
    found = []
    for path in sorted(ROOT.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level > 0:
                found += [f"{path.relative_to(ROOT)}:{node.lineno} imports {a.name} from .{node.module or ''}"
                          for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
    assert not found, "\n".join(found)
