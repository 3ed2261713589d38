"""The package's layers (docs/design.md, "Layers"): imports point down, never up.

Every ``import`` of every module, at the top or inside a function, is read from the source
with :mod:`ast`, so a lazy import cannot hide a wrong direction.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "rombench"

#: layer -> the layers it must never import
FORBIDDEN = {
    "errors": ("util", "config", "paths", "io", "rom", "fom", "stages", "report", "cli"),
    "paths": ("util", "config", "errors", "io", "rom", "fom", "stages", "report", "cli"),
    "config": ("util", "paths", "io", "rom", "fom", "stages", "report", "cli"),
    "util": ("io", "rom", "fom", "stages", "report", "cli", "paths"),
    "io": ("rom", "fom", "stages", "report", "cli"),
    "rom": ("fom", "stages", "report", "cli"),
    "fom": ("rom", "stages", "report", "cli"),
    "report": ("stages", "cli"),
    "stages": ("report", "cli"),
}


def layer_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "rombench" else None


def modules():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC.parent).with_suffix("")
        name = ".".join(p for p in rel.parts if p != "__init__")
        yield name, path


def imported(path: Path) -> set[str]:
    """Every rombench module ``path`` imports (``from rombench.a import b`` counts both
    ``rombench.a`` and ``rombench.a.b``: b may be a module)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}: a relative import (the test reads absolute ones)"
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in out if m.startswith("rombench.")}


def test_the_layers_are_the_package_folders():
    folders = {p.name for p in SRC.iterdir() if p.is_dir() and p.name != "__pycache__"}
    assert folders == {"util", "io", "rom", "fom", "stages", "report"}


@pytest.mark.parametrize("module,path", list(modules()), ids=lambda v: str(v))
def test_imports_point_down(module, path):
    own = layer_of(module)
    wrong = sorted(m for m in imported(path) if layer_of(m) in FORBIDDEN.get(own, ()))
    assert not wrong, f"{module} (layer {own!r}) imports {wrong}"


def test_the_checker_sees_a_lazy_upward_import(tmp_path):
    """The test above could not fail if :func:`imported` missed imports inside functions."""
    f = tmp_path / "m.py"
    f.write_text(
        "def f():\n    from rombench.stages import grom\n    import rombench.report.draw\n"
    )
    assert imported(f) >= {"rombench.stages.grom", "rombench.report.draw"}


def test_every_static_scene_is_a_static_scene():
    """Each module of the registry has what the G-ROM, ML and figure stages call."""
    from rombench.fom import STATIC_SCENES, StaticScene, fom_module

    for scene in STATIC_SCENES:
        module = fom_module(scene)
        assert isinstance(module, StaticScene), scene
        assert module.PARAM_NAMES and isinstance(module.PARAM_NAMES[-1], str)


def test_the_toy_problem_is_a_static_problem():
    from rombench.config import load_and_validate
    from rombench.fom import StaticProblem, fom_module

    cfg = load_and_validate(SRC.parents[1] / "config" / "toy.yaml")["scenes"]["spring_chain"]
    problem = fom_module("spring_chain").build_from_config(cfg, next(iter(cfg["parameter_sets"])))
    assert isinstance(problem, StaticProblem)
    assert fom_module("spring_chain").view_point(problem).shape == (2,)


def test_every_imported_library_is_a_declared_dependency():
    """`pip install .` brings what the package imports: each third-party module that any
    module of rombench imports (at the top or lazily) belongs to a distribution named in
    pyproject.toml's dependencies."""
    import importlib.metadata as md
    import re
    import sys
    import tomllib

    project = tomllib.loads((SRC.parents[1] / "pyproject.toml").read_text())["project"]
    declared = {
        re.split(r"[<>=!~ \[;]", d, maxsplit=1)[0].lower().replace("_", "-")
        for d in project["dependencies"]
    }
    distributions = md.packages_distributions()
    tops = set()
    for _, path in modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                tops |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                tops.add(node.module.split(".")[0])
    third_party = tops - set(sys.stdlib_module_names) - {"rombench", "__future__"}
    assert {"numpy", "torch", "skfem"} <= third_party  # the scan sees the imports
    missing = {}
    for top in sorted(third_party):
        names = {n.lower().replace("_", "-") for n in distributions.get(top, [top])}
        if not names & declared:
            missing[top] = sorted(names)
    assert not missing, f"imported but not in pyproject.toml dependencies: {missing}"
