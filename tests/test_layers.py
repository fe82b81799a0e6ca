"""The package's layers (README, Layout): each module imports only from its layer or below."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "vine_mujoco"
REFERENCE = {"kinematics", "interaction"}
MUJOCO = {"mjcf", "sim", "sweep", "libmujoco"}
LAYERS = [
    {"config", "__init__"},
    REFERENCE | MUJOCO,
    {"shape", "fidelity", "envs"},
    {"policies", "planning", "train", "evaluate", "render", "report", "bench"},
    {"cli"},
]


def _layer(name: str) -> int:
    return next(i for i, layer in enumerate(LAYERS) if name in layer)


def _package_imports(path: Path) -> set[str]:
    """Top-level vine_mujoco modules imported by the file at ``path``."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] == "vine_mujoco":
                if len(parts) > 1:
                    out.add(parts[1])
                else:
                    out.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] == "vine_mujoco" and len(parts) > 1:
                    out.add(parts[1])
    return out


def test_modules_import_only_from_their_layer_or_below():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        name = rel.parts[0].removesuffix(".py")
        if name == "__init__":
            continue  # the package root registers the env
        for dep in _package_imports(path) - {name}:
            if _layer(dep) > _layer(name):
                bad.append(f"{rel} imports {dep} (a higher layer)")
            if {name, dep} & REFERENCE and {name, dep} & MUJOCO:
                bad.append(f"{rel} imports {dep} (reference and MuJoCo model meet only above)")
            if dep == "cli":
                bad.append(f"{rel} imports the CLI")
    assert not bad, bad
