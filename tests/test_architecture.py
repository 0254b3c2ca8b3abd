"""The package's shape: dependencies flow one way (gaitref <- rl <- gaitref_cli) and no module imports
another that imports it back, at any depth, counting imports inside functions too."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).parents[1]
PACKAGES = ("gaitref", "rl", "gaitref_cli")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            parts = p.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """Project modules imported anywhere in ``path`` (``from pkg import mod`` counts as ``pkg.mod``)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        else:
            continue
        for name in names:
            while name and name not in modules:
                name = name.rpartition(".")[0]
            if name:
                out.add(name)
    return out


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {m: _imports(p, modules) - {m} for m, p in modules.items()}


def test_dependencies_flow_one_way():
    """gaitref imports neither rl nor the CLI; rl does not import the CLI."""
    for mod, deps in _graph().items():
        top = mod.split(".")[0]
        forbidden = {"gaitref": ("rl", "gaitref_cli"), "rl": ("gaitref_cli",), "gaitref_cli": ()}[top]
        bad = sorted(d for d in deps if d.split(".")[0] in forbidden)
        assert not bad, f"{mod} imports {bad}"


def test_no_import_cycle():
    """No module reaches itself through the imports of others (package __init__ files excluded: they
    import nothing of the project)."""
    graph = {m: {d for d in deps if not (ROOT / d.replace(".", "/") / "__init__.py").exists()}
             for m, deps in _graph().items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(d):] + [d]))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


#: Runtime dependencies the code does not import by name, and the job each does.
USED_INDIRECTLY = {
    "example-robot-data": "its robots folder is found through importlib.metadata (gaitref.robot)",
    "click": "typer's; pinned below Click 9",
    "tensorboard": "torch.utils.tensorboard's writer (rl.training)",
    "onnxscript": "torch.onnx's exporter (rl.runs.export)",
    "imageio-ffmpeg": "imageio's MP4 writer (videos)",
}
#: Distribution name -> the module it is imported as, where they differ.
MODULE_OF = {"pin": "pinocchio", "rsl-rl-lib": "rsl_rl"}


def test_every_runtime_dependency_has_a_job():
    """Each of pyproject's runtime dependencies is imported by gaitref, rl or gaitref_cli, or listed above with
    the job it does (placo, which only a benchmark used, left them for the [peers] extra)."""
    import re
    import tomllib

    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    names = [re.split(r"[<>=!~ \[]", d, maxsplit=1)[0].lower() for d in deps]
    imported = set()
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            for node in ast.walk(ast.parse(p.read_text())):
                if isinstance(node, ast.Import):
                    imported |= {a.name.split(".")[0] for a in node.names}
                elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                    imported.add(node.module.split(".")[0])
    idle = [n for n in names if n not in USED_INDIRECTLY and MODULE_OF.get(n, n.replace("-", "_")) not in imported]
    assert not idle, f"runtime dependencies nothing imports: {idle}"
    assert "placo" not in names
