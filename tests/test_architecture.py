"""The physics and control core imports no renderer, sink or world engine (ARCHITECTURE.md)."""

import subprocess
import sys

import pytest


@pytest.mark.parametrize(
    "modules",
    [
        "pure_courses.model",
        "pure_courses.control",
        "pure_courses.closed_loop, pure_courses.rider.torso",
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
