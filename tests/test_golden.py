"""Golden digests: every shipped course, default rider, gives the same frames and score card.

The default run is the scripted policy on the nominal profile with HACS3 and seed 0. The digests
below were computed before the package was reorganised; a refactor must keep them. Each frame's
``repr`` is exact (floats print their shortest round trip), so the frame digest is bit-for-bit.
The compiled hot path and the Python sources give the same digests (the second test).
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import pytest

from pure_courses import _speedups
from pure_courses.body import nominal_profile
from pure_courses.course import load_course
from pure_courses.paths import courses_dir
from pure_courses.runner import build_simulation
from pure_courses.scoring import ScoreKeeper

# course: (sha256 of the frames' reprs, sha256 of the score card JSON with sorted keys)
GOLDEN = {
    "braking": (
        "28d64f8b72bc995034155adf1709fcd8208103895f64a67f895e2381b7c90c7a",
        "805e65fb3421f34ac4f98d9e5820489711cf160caef923f3fff5e0e40d4d5394",
    ),
    "hallway-forward": (
        "15a0e02213416957468b3abac11e903672bf49b747910195140ada0fe7ac0700",
        "a2e5f3169f6a8ab622f8e60350f57354cdbb29dcb12f26b0a7345ec0c170c822",
    ),
    "indoor": (
        "cb3e89f760c3bf6e5b14c1fa3fde785dc913607938dd653edefd794e25d1b0ba",
        "862eec4094c26682fc8ca33c56bc9f1186503a4a3116ffabb32df8a62d2a2587",
    ),
    "projected-sweep": (
        "db7e16f8548be1c31be701f88fe94ce5c556172407b32e63077c7714d0e87a6c",
        "b4fc5c7ddebb3822d9981432da276571ba5d63e688d9b74689245dc216990712",
    ),
    "sideways": (
        "2d8717dec3aa0e908c4a4441bf7400258e605c99335f24a67461ea1f2695020b",
        "85901ddc3a325a5c23aa2b4cbca7f5785809560a306e67b529de2b5b621e4a22",
    ),
    "slalom": (
        "ce1a13c3c1b8d64296abf0161bfe1ec8e3728a747667c15b0e9d4a81475fe9a1",
        "c0db70b626251ca5ca23231f82045c993bc2b52144d6739ed3ccb16fb37910b3",
    ),
    "turn-left-0.6": (
        "e7654fa9b367e00c9051691552bcfd10417f773394f36e469131568d57e71e45",
        "17da23674df7d625c7ff7977edb5ac9235efbe9a190659d95c1098570c96496f",
    ),
    "turn-left-0.9": (
        "679e54e1f000c25ed826a5f6a5014e8d6457a9a897d773147c7a76068d407a47",
        "94bc5a43481a4ee527e5c00f76dbe1c29267c5eeeb53c9899916547d2da7511d",
    ),
    "turn-left-1.2": (
        "e6bd9f7c750c8a6ecf09d63431e8673ab2fa512728ffa72e3f68218ef93aec87",
        "462a9ed02c3291caf897481ea874ef7174f1cbf71faef56f222165467a22d716",
    ),
    "turn-right-0.6": (
        "804b76bba4b0327720d1650e98db4239b2c95030c81d2f7e345e92273543aff1",
        "bf15d62abb2eff7dc1d170ee0f34e0ce99af075c7e1bb7c569a489c4b5418e6c",
    ),
    "turn-right-0.9": (
        "7493dcd8b4584695b519f5530933669d389cea3e8fcf6a994c94a73636f4d32a",
        "f2958712f8a3c919d13cc1124dcbd9fd361ad86dbd58adea5a0310019a1bd60d",
    ),
    "turn-right-1.2": (
        "c175142aafe14ae76a3e944bae0ebc05d7fd53593960898184cb352f78584dd6",
        "62d9ed987e0f8b2b9ac74d175f5ee4d1869102e7999a4f7f7b357dd3c6da28c3",
    ),
}


class _FrameDigest:
    def __init__(self) -> None:
        self.sha = hashlib.sha256()
        self.frames = 0

    def on_frame(self, frame) -> None:
        self.sha.update(repr(frame).encode())
        self.frames += 1


def digests(course: str) -> tuple[str, str, int]:
    """(frames digest, card digest, frame count) of the default run of a shipped course."""
    sim = build_simulation(
        load_course(courses_dir() / f"{course}.yaml"), nominal_profile(), "hacs3", None, 0
    )
    keeper = ScoreKeeper.for_simulation(sim, {"policy": "scripted"})
    frames = _FrameDigest()
    sim.add_observer(keeper)
    sim.add_observer(frames)
    sim.run()
    card = json.dumps(keeper.card.to_dict(), sort_keys=True)
    return frames.sha.hexdigest(), hashlib.sha256(card.encode()).hexdigest(), frames.frames


def test_every_shipped_course_has_a_golden_digest():
    assert sorted(GOLDEN) == sorted(p.stem for p in courses_dir().glob("*.yaml"))


@pytest.mark.parametrize("course", sorted(GOLDEN))
def test_default_run_matches_its_golden_digests(course):
    frames, card, count = digests(course)
    assert count > 100  # a whole run, not an early end
    assert (frames, card) == GOLDEN[course], f"{course}: frames or score card changed"


_OTHER_MODE = """
import json, sys
sys.path.insert(0, sys.argv[1])
from test_golden import GOLDEN, digests
from pure_courses import _speedups
print(json.dumps({"how": _speedups.describe(),
                  "got": {c: list(digests(c)[:2]) for c in GOLDEN}}))
"""


@pytest.mark.slow
def test_the_other_build_gives_the_same_digests():
    """Compiled in this process -> from the sources in a child, and the other way round."""
    env = dict(os.environ)
    compiled = bool(_speedups.compiled_modules())
    env.pop(_speedups.ENV_PURE_PYTHON, None)
    if compiled:
        env[_speedups.ENV_PURE_PYTHON] = "1"
    out = subprocess.run(
        [sys.executable, "-c", _OTHER_MODE, os.path.dirname(__file__)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    if compiled:
        assert result["how"] == "pure Python"
    got = {c: tuple(v) for c, v in result["got"].items()}
    assert got == GOLDEN, f"child ran {result['how']}"


if __name__ == "__main__":  # prints the digests of the current code, in GOLDEN's form
    for name in sorted(p.stem for p in courses_dir().glob("*.yaml")):
        frames_digest, card_digest, _ = digests(name)
        print(f'    "{name}": (\n        "{frames_digest}",\n        "{card_digest}",\n    ),')
