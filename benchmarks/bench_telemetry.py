"""Cost of the Rerun sink: a course run with and without ``--rerun out.rrd``, and the file size.

    .venv/bin/python benchmarks/bench_telemetry.py [--courses braking indoor ...] [--repeat 11]

Each run is what ``pure-courses run COURSE`` does (scripted nominal rider, HACS3, score keeper
attached), with and without the .rrd sink, alternated ``--repeat`` times in one process so the
machine's load hits both alike. Shown: the fastest of the repeats (load from other processes
only adds time) of wall time and of process CPU time (the SDK's encoder and writer threads
included), the increase they give, and, for the spread, the median ratio of back-to-back pairs
("paired"). The sink's fixed cost (opening the recording, the blueprint,
the static course; closing the file) is part of the run with the sink, and is measured apart too
("fixed": open and close a recording with no frame); "µs/step" is the rest of the difference per
simulated step. ``import rerun`` (paid once per process) is reported
apart. Size: the .rrd per simulated minute. Last, the sink alone: the same run's frames fed to a
sink without the loop (its own cost, free of what the load and the loop's caches add), as a share
of the loop's wall time. The files go to a temporary directory.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from pure_courses.course import load_course
from pure_courses.paths import courses_dir
from pure_courses.rider import nominal_profile
from pure_courses.runner import build_simulation
from pure_courses.scoring import ScoreKeeper


def one_run(course, rrd: Path | None) -> tuple[float, float, float, int]:
    """(wall [s], cpu [s], simulated [s], steps) of one scored run, recorded to ``rrd`` if given."""
    sim = build_simulation(course, nominal_profile(), "hacs3", None, 0, "scripted")
    sim.add_observer(ScoreKeeper.for_simulation(sim))
    t0, c0 = time.perf_counter(), time.process_time()
    if rrd is not None:
        from pure_courses.telemetry import attach_rerun

        attach_rerun(sim, str(rrd))
    result = sim.run()
    return time.perf_counter() - t0, time.process_time() - c0, result.t, result.steps


def fixed_cost(course, rrd: Path, repeat: int) -> float:
    """Wall time [s] to open and close a recording with no frame (blueprint, static course,
    properties, file footer): the fastest of ``repeat``."""
    from pure_courses.telemetry.rerun import RerunSink

    sim = build_simulation(course, nominal_profile(), "hacs3", None, 0, "scripted")
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        RerunSink(sim, str(rrd)).close()
        samples.append(time.perf_counter() - t0)
    return min(samples)


class _Frames:
    """Observer keeping the frames, to replay them into a sink alone."""

    def __init__(self) -> None:
        self.frames: list = []

    def on_frame(self, frame) -> None:
        self.frames.append(frame)


def sink_alone(course, rrd: Path, repeat: int) -> tuple[float, float, float, int]:
    """The sink's own process CPU [s] on the recorded frames of a run, without the loop:
    (open, frames, close, number of frames), the fastest of ``repeat``."""
    from pure_courses.telemetry.rerun import RerunSink

    sim = build_simulation(course, nominal_profile(), "hacs3", None, 0, "scripted")
    log = _Frames()
    sim.add_observer(log)
    sim.run()
    samples = []
    for _ in range(repeat):
        c0 = time.process_time()
        sink = RerunSink(sim, str(rrd))
        c1 = time.process_time()
        for f in log.frames:
            sink.on_frame(f)
        c2 = time.process_time()
        sink.close()
        samples.append((c1 - c0, c2 - c1, time.process_time() - c2))
    return (*(min(s[i] for s in samples) for i in range(3)), len(log.frames))


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--courses", nargs="+", default=["braking", "turn-left-0.9", "slalom", "indoor"]
    )
    ap.add_argument("--repeat", type=int, default=11)
    args = ap.parse_args()
    t0 = time.perf_counter()
    import rerun  # noqa: F401  (what the first --rerun of a process pays)

    print(f"import rerun: {time.perf_counter() - t0:.3f} s (once per process)\n")
    print(
        f"{'course':14s} {'sim s':>6s} {'wall off':>9s} {'wall on':>8s} {'wall +':>7s} "
        f"{'paired':>8s} "
        f"{'cpu off':>8s} {'cpu on':>7s} {'cpu +':>6s} {'MB':>6s} {'MB/sim min':>10s} "
        f"{'fixed ms':>8s} {'µs/step':>7s}"
    )
    alone = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.courses:
            course = load_course(courses_dir() / f"{name}.yaml")
            rrd = Path(tmp) / f"{name}.rrd"
            one_run(course, None)  # warm caches (designs, imports)
            one_run(course, rrd)
            off, on = [], []
            for _ in range(args.repeat):
                off.append(one_run(course, None))
                on.append(one_run(course, rrd))
            # Load from other processes only ever adds time: the fastest of the repeats is the
            # best estimate of a run's own cost (the paired ratio shows the spread).
            w0, w1 = (min(r[0] for r in runs) for runs in (off, on))
            c0, c1 = (min(r[1] for r in runs) for runs in (off, on))
            paired = statistics.median(b[0] / a[0] for a, b in zip(off, on, strict=True))
            sim_s, steps = on[-1][2], on[-1][3]
            size = rrd.stat().st_size / 1e6
            fixed = fixed_cost(course, Path(tmp) / "empty.rrd", args.repeat)
            per_step = (w1 - w0 - fixed) / steps
            print(
                f"{name:14s} {sim_s:6.2f} {w0:9.3f} {w1:8.3f} {100 * (w1 / w0 - 1):6.1f}% "
                f"{100 * (paired - 1):7.1f}% {c0:8.3f} {c1:7.3f} {100 * (c1 / c0 - 1):5.1f}% "
                f"{size:6.2f} "
                f"{size / (sim_s / 60.0):10.2f} {1e3 * fixed:8.1f} {1e6 * per_step:7.1f}"
            )
            alone.append((name, w0, sink_alone(course, Path(tmp) / "alone.rrd", args.repeat)))
    print("\nthe sink alone on a run's recorded frames (process CPU, fastest of the repeats):")
    print(f"{'course':14s} {'open ms':>8s} {'µs/frame':>9s} {'close ms':>9s} {'total/loop':>10s}")
    for name, loop_s, (c_open, c_frames, c_close, n) in alone:
        total = c_open + c_frames + c_close
        print(
            f"{name:14s} {1e3 * c_open:8.1f} {1e6 * c_frames / n:9.1f} {1e3 * c_close:9.1f} "
            f"{100 * total / loop_s:9.1f}%"
        )


if __name__ == "__main__":
    main()
