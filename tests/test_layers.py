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
    {"cli"},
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
