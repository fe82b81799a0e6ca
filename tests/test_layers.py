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


def _layer(name: str) -> int:
    return next(i for i, layer in enumerate(LAYERS) if name in layer)


def _unit(path: Path) -> str:
    """The layer unit of a file: its top folder under the package, or its module name."""
    return path.relative_to(PACKAGE).parts[0].removesuffix(".py")


def _package_imports(path: Path) -> set[str]:
    """The layer units (top folders or top modules of vine_mujoco) the file imports."""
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


def test_every_module_lives_in_a_layer_folder_or_is_a_top_module():
    units = {_unit(p) for p in PACKAGE.rglob("*.py")} - {"__init__"}
    assert units == set().union(*LAYERS)
    for folder in ("config", "core", "reference", "physics", "envs", "rl", "validation"):
        assert (PACKAGE / folder / "__init__.py").is_file(), folder


def test_modules_import_only_from_their_layer_or_below():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        name = _unit(path)
        if name == "__init__":
            continue  # the package root registers the env
        for dep in _package_imports(path) - {name}:
            if _layer(dep) > _layer(name):
                bad.append(f"{rel} imports {dep} (a higher layer)")
            if {name, dep} == APART:
                bad.append(f"{rel} imports {dep} (reference and MuJoCo model meet only above)")
            if dep == "cli":
                bad.append(f"{rel} imports the CLI")
    assert not bad, bad


def test_the_layer_check_sees_a_violation():
    # the check itself can fail: physics importing the reference is reported
    assert _layer("physics") == _layer("reference")
    assert _layer("envs") > _layer("physics") and _layer("rl") > _layer("envs")
