"""The package's layers and the allowed import directions (ARCHITECTURE.md, README "Layout");
the physics and control core imports no renderer, sink or world engine.

Every module of ``pure_courses`` belongs to exactly one layer of :data:`LAYERS` (bottom first);
a module may import its own layer and the layers below, never one above, and no two modules
import each other, directly or through others — whether the import is at module level or
inside a function (a lazy import is still a dependency). The one exception is the package
root's ``__getattr__``, the lazy entry to the Python API (``pure_courses.run``...).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import pure_courses

PACKAGE = Path(pure_courses.__file__).resolve().parent

# (layer, module prefixes), bottom first. A prefix names a module or a whole folder.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    (
        "base: errors, paths, the compiled-module guard, the bounded YAML reader",
        (
            "pure_courses",
            "pure_courses._speedups",
            "pure_courses.errors",
            "pure_courses.paths",
            "pure_courses.config",
            "pure_courses.config.reader",
            "pure_courses.config.base",
            "pure_courses.config.kinds",
            "pure_courses.config.keys",
            "pure_courses.config.drivetrain",
            "pure_courses._gym_registration",
        ),
    ),
    ("model: parameters, planar EOM, yaw, pHRI, motors", ("pure_courses.model",)),
    ("control: LQR, cascade, schemes, spin, sensors", ("pure_courses.control",)),
    (
        "body: profile, its file model, torso layer, human",
        ("pure_courses.body", "pure_courses.config.profile"),
    ),
    (
        "course: model, geometry, its file model, generator",
        ("pure_courses.course", "pure_courses.config.course"),
    ),
    ("world: the pymunk space", ("pure_courses.world",)),
    ("loop: closed loop, simulation, perception", ("pure_courses.loop",)),
    ("policies: riders by name", ("pure_courses.policies", "pure_courses.config.policy")),
    ("scoring: the score card", ("pure_courses.scoring",)),
    ("recording: record and replay runs", ("pure_courses.recording", "pure_courses.config.record")),
    (
        "runs: one run from a spec, cohorts, tuning",
        (
            "pure_courses.runner",
            "pure_courses.cohort",
            "pure_courses.config.cohort",
            "pure_courses.tune",
        ),
    ),
    (
        "view and outputs: pygame-ce painter, practice, snapshots, video, terminal cards, files",
        ("pure_courses.view", "pure_courses.report", "pure_courses.outputs"),
    ),
    ("telemetry: Rerun", ("pure_courses.telemetry",)),
    (
        "batch: specs, executors, journal",
        ("pure_courses.batch", "pure_courses.journal", "pure_courses.config.batch"),
    ),
    ("study: braking, human braking, robustness", ("pure_courses.study",)),
    (
        "Python API and Gymnasium environment",
        ("pure_courses.api", "pure_courses.env", "pure_courses._gym_registration"),
    ),
    (
        "command line (cli/: one module per command group) and file checks",
        ("pure_courses.cli", "pure_courses.config.check", "pure_courses.config.schemas"),
    ),
]


# Imports against the direction, each with its reason; keep this list empty where you can.
ALLOWED_UPWARD = {
    ("pure_courses.batch", "pure_courses.api"): "pure_courses.batch(...) is the API's batch: the "
    "module, which shares the function's name, forwards calls to it",
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the longest prefix naming ``module``."""
    best, found = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            matches = module == prefix or module.startswith(prefix + ".")
            if matches and len(prefix) > best and (prefix != "pure_courses" or module == prefix):
                best, found = len(prefix), i
    if found is None:
        raise AssertionError(f"{module} is in no layer of tests/test_layers.py: add it")
    return found


def imports_of(module: str, source: str | None = None) -> set[str]:
    """The package modules ``module`` imports (its file, or ``source``), at module level or in a
    function."""
    if source is None:
        source = MODULES[module].read_text(encoding="utf-8")
    tree = ast.parse(source)
    skip: set[int] = set()
    if module == "pure_courses":  # the lazy API entry (see the module docstring)
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and node.name == "__getattr__":
                skip.update(id(n) for n in ast.walk(node))
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "pure_courses":
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "pure_courses")
    return {m for m in found if m in MODULES and m != module}


GRAPH = {m: imports_of(m) for m in MODULES}


def test_every_module_has_a_layer():
    for module in MODULES:
        layer_of(module)


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    upward = []
    for module, deps in sorted(graph.items()):
        for dep in sorted(deps):
            if layer_of(dep) > layer_of(module) and (module, dep) not in ALLOWED_UPWARD:
                upward.append(
                    f"{module} ({LAYERS[layer_of(module)][0].split(':')[0]}) imports {dep} "
                    f"({LAYERS[layer_of(dep)][0].split(':')[0]})"
                )
    return upward


def test_no_module_imports_a_layer_above_its_own():
    upward = upward_imports(GRAPH)
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_import_cycles():
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    cycles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(GRAPH[node]):
            if state.get(dep) == 1:
                cycles.append(" -> ".join([*stack[stack.index(dep) :], dep]))
            elif dep not in state:
                visit(dep, stack)
        stack.pop()
        state[node] = 2

    for module in sorted(GRAPH):
        if module not in state:
            visit(module, [])
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_the_checker_sees_a_lazy_upward_import():
    lazy = "def f():\n    from pure_courses.loop.sim import Simulation\n    return Simulation\n"
    graph = {"pure_courses.model.planar": imports_of("pure_courses.model.planar", lazy)}
    assert graph["pure_courses.model.planar"] == {"pure_courses.loop.sim"}
    assert upward_imports(graph) == [
        "pure_courses.model.planar (model) imports pure_courses.loop.sim (loop)"
    ]


@pytest.mark.parametrize(
    "modules",
    [
        "pure_courses.model",
        "pure_courses.control",
        "pure_courses.loop.closed_loop, pure_courses.body.torso",
    ],
)
@pytest.mark.slow
def test_core_imports_no_pygame_rerun_or_pymunk(modules):
    code = (
        f"import sys; import {modules}; "
        "bad = [m for m in ('pygame', 'rerun', 'pymunk') if m in sys.modules]; "
        "print(', '.join(bad)); sys.exit(1 if bad else 0)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, f"{modules} imported: {proc.stdout.strip()} {proc.stderr}"


@pytest.mark.slow
def test_cli_help_does_not_load_the_heavy_packages():
    code = (
        "import sys; from pure_courses.cli import build_parser; build_parser(); "
        "bad = [m for m in ('pygame', 'rerun', 'casadi', 'ray', 'matplotlib') if m in sys.modules]; "
        "print(', '.join(bad)); sys.exit(1 if bad else 0)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, f"building the CLI imported: {proc.stdout.strip()} {proc.stderr}"


def test_setup_compiles_existing_modules_and_every_pxd_sits_beside_its_source():
    import ast as _ast

    setup = (PACKAGE.parent / "setup.py").read_text(encoding="utf-8")
    tree = _ast.parse(setup)
    compiled = next(
        _ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, _ast.Assign) and getattr(node.targets[0], "id", "") == "COMPILED"
    )
    missing = [m for m in compiled if m not in MODULES]
    assert not missing, f"setup.py COMPILED names modules that do not exist: {missing}"
    for pxd in PACKAGE.rglob("*.pxd"):
        name = ".".join(pxd.relative_to(PACKAGE.parent).with_suffix("").parts)
        assert pxd.with_suffix(".py").is_file(), f"{pxd} has no .py beside it"
        assert name in compiled, f"{name} has a .pxd but is not in setup.py's COMPILED"
        for cimported in _speedups_cimports(pxd):
            assert cimported in compiled, f"{pxd.name} cimports {cimported}, not compiled"


def _speedups_cimports(pxd: Path) -> list[str]:
    import re

    return re.findall(r"^from\s+(\S+)\s+cimport\b", pxd.read_text(), flags=re.MULTILINE)
