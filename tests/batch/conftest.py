"""A small, fast batch for the batch tests: two tiny courses and a prescribed lean."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

COURSE = """\
name: {name}
arena: {{min: [0, 0], max: [8, 4]}}
start: {{x: 1.0, y: 2.0, heading_deg: 0}}
time_limit_s: {limit}
walls:
  - [[0, 0], [8, 0], [8, 4], [0, 4], [0, 0]]
tape:
  - [[3.0, 0.5], [3.0, 3.5]]
route: [[1.0, 2.0], [6.0, 2.0]]
goal: {{center: [6.0, 2.0], radius: 0.4}}
"""

POLICY = """\
name: timeline
points: [[0, 0, 0, 0], [0.6, 0, 0, 0], [1.2, 0.15, 0, 0]]
"""


@pytest.fixture
def batch_dir(tmp_path):
    (tmp_path / "courses").mkdir()
    (tmp_path / "courses" / "short-a.yaml").write_text(COURSE.format(name="short-a", limit=3.0))
    (tmp_path / "courses" / "short-b.yaml").write_text(COURSE.format(name="short-b", limit=2.5))
    (tmp_path / "lean.yaml").write_text(POLICY)
    (tmp_path / "spec.yaml").write_text(
        textwrap.dedent(
            """\
            courses: [courses/*.yaml]
            riders: [nominal]
            schemes:
              hacs1: {nu_p: [0.2, 0.5, 0.8]}
              hics1: {nu: [0.2, 0.5, 0.8]}
            seeds: 1
            policy: lean.yaml
            """
        )
    )
    return tmp_path


def cli(*args, cwd, timeout=300, check=True):
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc
