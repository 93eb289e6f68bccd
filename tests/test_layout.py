"""The package's house rules: its sub-packages are its layers, and imports go one way (bottom
to top); no cycle; no module imports ``src`` itself; no file over 400 lines; the metrics load
without the simulator or torch; the face (``import src``) is lazy and keeps its names."""
from __future__ import annotations

import ast
import graphlib
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
LAYERS = ("", "world", "learning", "measures", "figures", "experiments")
"""Bottom to top: the root's shared modules (errors, options, version), then one sub-package a
layer. A module may import from its own package or from a package below it, never above."""
ROOT_FILES = {"__init__.py", "__main__.py", "errors.py", "options.py", "version.py"}
TOP = {"__init__", "__main__"}
"""The face and the command line sit on top of every layer."""


def module_name(path: Path) -> str:
    """``src/world/rooms.py`` -> ``world.rooms``; ``src/world/__init__.py`` -> ``world``."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" and len(parts) > 1 else parts)


MODULES = {module_name(p): p for p in sorted(SRC.rglob("*.py"))}


def package(name: str) -> str:
    """The layer of a module: its sub-package, or '' for the root's files."""
    first = name.split(".")[0]
    return first if first in LAYERS else ""


def resolve(name: str, node: ast.ImportFrom) -> set[str]:
    """The package modules a relative ``from ... import`` in module ``name`` names."""
    is_pkg = MODULES[name].name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    if name in TOP:
        base = []
    base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
    target = ".".join(base + ([node.module] if node.module else []))
    found = set()
    for a in node.names:
        full = f"{target}.{a.name}".lstrip(".")
        found.add(full if full in MODULES else target)
    return found


def imports(name: str) -> set[str]:
    """The package modules that module ``name`` imports, inside functions included ('src': the
    package itself)."""
    tree = ast.parse(MODULES[name].read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            found |= resolve(name, node)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "src":
            found.add("src")
        elif isinstance(node, ast.Import):
            found |= {"src" for a in node.names if a.name.split(".")[0] == "src"}
    return found - {name}


def back_arrows(name: str, deps: set[str]) -> list[str]:
    """The imports of ``name`` that point up, into a layer above its own."""
    if name in TOP:
        return []
    return sorted(d for d in deps if d != "src" and LAYERS.index(package(d)) > LAYERS.index(package(name)))


def test_the_root_holds_only_the_face_and_what_every_layer_uses():
    assert {p.name for p in SRC.glob("*.py")} == ROOT_FILES
    assert {p.name for p in SRC.iterdir() if p.is_dir() and p.name != "__pycache__"} == set(LAYERS[1:])


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_go_one_way(name):
    deps = imports(name)
    assert "src" not in deps, f"{name} imports the package itself (which imports everything)"
    unknown = sorted(d for d in deps if d not in MODULES)
    assert not unknown, f"{name}: an import names no module of the package: {unknown}"
    assert not back_arrows(name, deps), f"{name} ({package(name) or 'root'}) imports from above: {back_arrows(name, deps)}"


def test_a_planted_back_arrow_is_caught():
    """The rule itself can fail: a world module importing from learning is an upward import."""
    tree = ast.parse("from ..learning.model import PredictiveModel")
    found = resolve("world.rooms", tree.body[0])
    assert found == {"learning.model"} and back_arrows("world.rooms", found) == ["learning.model"]
    assert back_arrows("learning.model", resolve("learning.model", ast.parse("from ..world.rooms import Room").body[0])) == []


def test_no_import_cycle():
    graph = {m: imports(m) - {"src", m} for m in MODULES}
    # a package's __init__ naming its own modules is not a cycle through them
    graph = {m: {d for d in deps if not (MODULES[d].name == "__init__.py" and m.startswith(d + "."))}
             for m, deps in graph.items()}
    graphlib.TopologicalSorter(graph).prepare()   # raises CycleError on a cycle


def test_package_init_is_light():
    assert imports("__init__") <= {"world.registration", "version"}
    for pkg in ("world", "learning", "measures", "experiments"):
        assert imports(pkg) == set(), f"src/{pkg}/__init__.py only describes its modules"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_over_400_lines(name):
    assert len(MODULES[name].read_text().splitlines()) <= 400


def test_metrics_load_no_simulator_and_no_torch():
    code = ("import sys, src, src.measures.stats, src.measures.verdicts, src.measures.metrics; src.metrics; "
            "print(sorted(m for m in ('pymunk', 'torch', 'gymnasium.envs.box2d') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_import_src_loads_nothing_heavy():
    code = "import sys, src; print(sorted(m for m in ('pymunk', 'torch', 'matplotlib', 'src.world.physics') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


FACE = ("make_room", "Room", "Wall", "ROOM_NAMES", "render", "cast", "World", "Trajectory", "collect", "walk",
        "FlatlandEnv", "InputError", "ModelConfig", "PredictiveModel", "TrainConfig", "RunOptions", "Run",
        "load_run", "train", "encode", "predict", "metrics", "ENV_IDS", "__version__")
"""Every public name ``import src`` had before the folders (version 0.1.0)."""


def test_public_names_resolve():
    import src

    assert set(FACE) <= set(src.PUBLIC) <= set(dir(src))
    for name in src.PUBLIC:
        assert getattr(src, name) is not None, name
    with pytest.raises(AttributeError):
        src.no_such_name
    with pytest.raises(AttributeError):
        src.probe   # a module path of 0.1.0: it moved to src.measures.probe, with no shim
