"""The package's layers: one folder per layer, each importing only from its layer or below."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "vine_mujoco"
LAYERS = [
    {"config"},
    {"core"},
    {"reference", "physics"},
    {"envs"},
    {"rl"},
    {"validation"},
    {"render", "report"},
    {"cli", "__main__"},
]
"""Lowest first. ``reference`` (the analytic models) and ``physics`` (the MuJoCo model)
share a layer and never import each other: they meet in the envs, validation and tests."""
APART = {"reference", "physics"}
FOLDERS = ("config", "core", "reference", "physics", "envs", "rl", "validation")


def _layer(name: str) -> int:
    return next(i for i, layer in enumerate(LAYERS) if name in layer)


def _unit(path: Path, root: Path) -> str:
    """The layer unit of a file: its top folder under the package, or its module name."""
    return path.relative_to(root).parts[0].removesuffix(".py")


def _package_imports(path: Path) -> set[str]:
    """The layer units (top folders or top modules of vine_mujoco) the file imports.

    Every import counts, at the top of the file or deferred inside a function.
    """
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] == "vine_mujoco":
                if len(parts) > 1:
                    out.add(parts[1])
                else:
                    out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            raise AssertionError(f"{path}: relative import; use vine_mujoco.* paths")
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] == "vine_mujoco" and len(parts) > 1:
                    out.add(parts[1])
    return out


def layer_violations(root: Path) -> list[str]:
    """Every import in the package at ``root`` that runs up the layers or across APART."""
    bad = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        name = _unit(path, root)
        if name == "__init__":
            continue  # the package root registers the env
        for dep in _package_imports(path) - {name}:
            if _layer(dep) > _layer(name):
                bad.append(f"{rel} imports {dep} (a higher layer)")
            if {name, dep} == APART:
                bad.append(f"{rel} imports {dep} (reference and MuJoCo model meet only above)")
    return bad


def test_every_module_lives_in_a_layer_folder_or_is_a_top_module():
    units = {_unit(p, PACKAGE) for p in PACKAGE.rglob("*.py")} - {"__init__"}
    assert units == set().union(*LAYERS)
    for folder in FOLDERS:
        assert (PACKAGE / folder / "__init__.py").is_file(), folder


def test_modules_import_only_from_their_layer_or_below():
    assert layer_violations(PACKAGE) == []


def test_the_layer_check_reports_made_up_violations(tmp_path):
    for folder in FOLDERS:
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "__init__.py").write_text("")
    (tmp_path / "config" / "bad.py").write_text("from vine_mujoco.core.geometry import as_axes\n")
    (tmp_path / "physics" / "bad.py").write_text(
        "def f():\n    from vine_mujoco.reference import kinematics\n"  # deferred counts too
    )
    (tmp_path / "core" / "bad.py").write_text("import vine_mujoco.envs.nav\n")
    (tmp_path / "core" / "good.py").write_text("from vine_mujoco.config import VineConfig\n")
    assert sorted(layer_violations(tmp_path)) == [
        "config/bad.py imports core (a higher layer)",
        "core/bad.py imports envs (a higher layer)",
        "physics/bad.py imports reference (reference and MuJoCo model meet only above)",
    ]


def _module_name(path: Path, root: Path) -> str:
    parts = ("vine_mujoco", *path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path: Path, known: set[str]) -> set[str]:
    """The package's modules that the file imports, wherever in the file (deferred too).

    ``from A import B`` counts as importing ``A.B`` when that is a module, else ``A``.
    """
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                out.add(sub if sub in known else node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out & known


def import_cycles(root: Path) -> list[list[str]]:
    """Cycles among the package's modules, counting every import (deferred ones too).

    A package's ``__init__`` re-exporting its own submodules is not a cycle: edges from a
    module to the ``__init__`` of a package that contains it are left out.
    """
    paths = {_module_name(p, root): p for p in root.rglob("*.py")}
    known = set(paths)
    graph = {
        m: {d for d in _imported_modules(p, known) if d != m and not m.startswith(d + ".")}
        for m, p in paths.items()
    }
    cycles, state = [], {}

    def visit(m: str, stack: list[str]) -> None:
        state[m] = "open"
        for d in sorted(graph[m]):
            if state.get(d) == "open":
                cycles.append(stack[stack.index(d) :] + [d])
            elif d not in state:
                visit(d, [*stack, d])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    return cycles


def test_no_import_cycles_deferred_or_not():
    assert import_cycles(PACKAGE) == []


def test_the_cycle_check_reports_a_deferred_cycle(tmp_path):
    (tmp_path / "envs").mkdir()
    (tmp_path / "envs" / "__init__.py").write_text("from vine_mujoco.envs.a import A\n")
    (tmp_path / "envs" / "a.py").write_text("from vine_mujoco.envs import b\nA = 1\n")
    (tmp_path / "envs" / "b.py").write_text("def f():\n    from vine_mujoco.envs.a import A\n")
    assert import_cycles(tmp_path) == [
        ["vine_mujoco.envs.a", "vine_mujoco.envs.b", "vine_mujoco.envs.a"]
    ]
