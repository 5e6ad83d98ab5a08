"""Cost of the Rerun sink: a course run with and without ``--rerun out.rrd``, and the file size.

    .venv/bin/python benchmarks/bench_telemetry.py [--courses braking indoor ...] [--repeat 11]
        [--cli-repeat 15] [--overwrite]

Table 0, the command: ``pure-courses run COURSE`` and ``pure-courses run COURSE --rerun
out.rrd`` as a user runs them (a new process each, start-up and imports included), alternated
``--cli-repeat`` times after one untimed run of each (which fills the prebuilt cache, see
``pure_courses.telemetry.prebuilt``); wall time, fastest and median, and the median ratio of
back-to-back pairs.

Tables 1–3 look inside one process. Each run is what ``pure-courses run COURSE`` does (scripted
nominal rider, HACS3, score keeper attached), with and without the .rrd sink, alternated
``--repeat`` times so the machine's load hits both alike. The timed region of a recorded run is
``attach_rerun`` (opening the recording) through ``sim.run()`` returning (the file closed, footer
written, complete).

Table 1, per course: the fastest of the repeats (load from other processes only adds time) of
wall time and of process CPU time (the SDK's encoder and writer threads included), the increase
they give, and, for the spread, the median ratio of back-to-back pairs ("paired"). "main" is the
extra CPU of the interpreter's thread (the sink's Python and the SDK calls it waits in), "SDK" the
CPU of the SDK's own threads (batcher, forwarder, file writer: encoding, compression, footer;
median of the recorded runs) — on a machine whose second core is free these overlap the loop,
on a loaded one they add to it. Size: the .rrd per simulated minute.

Table 2, the fixed cost: opening and closing a recording with no frame (blueprint, static
course, properties, score card, file footer), wall and process CPU, the fastest of the repeats;
"cold" is the very first recording of a course (the blueprint and static course are built through
the SDK's classes, then kept on disk), "new proc." the first recording of a course in a process
that finds them on disk, "warm" every later one. What a process imports to record (once) is
reported apart: the telemetry modules with the prebuilt cache, and ``rerun`` without it.

Table 3, the sink alone: the same run's frames fed to a sink without the loop (its own cost, free
of what the load and the loop's caches add): open, per frame, close, process CPU, as a share of
the loop's CPU. The files go to a temporary directory: every recording to a new file, as a batch
with ``--rerun-dir`` or a user keeping each run has it (the last one is removed after its run,
outside the timed region); ``--overwrite`` writes every recording over the same file, as repeated
``pure-courses run ... --rerun out.rrd`` does, which adds the file system's cost of truncating the
old file (on this machine's ext4 with ``discard``, ~1 ms and more per MB) to the recorded runs.
"""

from __future__ import annotations

import argparse
import itertools
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pure_courses.course import load_course
from pure_courses.paths import courses_dir
from pure_courses.rider import nominal_profile
from pure_courses.runner import build_simulation
from pure_courses.scoring import ScoreKeeper


def _simulation(course):
    sim = build_simulation(course, nominal_profile(), "hacs3", None, 0, "scripted")
    sim.add_observer(ScoreKeeper.for_simulation(sim))
    return sim


def one_run(course, rrd: Path | None) -> tuple[float, float, float, float, int]:
    """(wall [s], process cpu [s], main-thread cpu [s], simulated [s], steps) of one scored run,
    recorded to ``rrd`` if given."""
    sim = _simulation(course)
    t0, c0, m0 = time.perf_counter(), time.process_time(), time.thread_time()
    if rrd is not None:
        from pure_courses.telemetry import attach_rerun

        attach_rerun(sim, str(rrd))
    result = sim.run()
    wall, cpu, main = time.perf_counter() - t0, time.process_time() - c0, time.thread_time() - m0
    return wall, cpu, main, result.t, result.steps


class Files:
    """Where the recordings go: a new file each time (the previous one removed), or, with
    ``overwrite``, always the same one."""

    def __init__(self, tmp: str, overwrite: bool) -> None:
        self.tmp, self.overwrite, self.last = Path(tmp), overwrite, None
        self._n = itertools.count()

    def next(self, name: str) -> Path:
        if self.last is not None and not self.overwrite:
            self.last.unlink(missing_ok=True)
        self.last = self.tmp / (f"{name}.rrd" if self.overwrite else f"{name}-{next(self._n)}.rrd")
        return self.last


def _clear_caches(disk: bool) -> None:
    """Forget this process's prebuilt content; with ``disk``, the cache on disk too."""
    from pure_courses.telemetry import prebuilt

    prebuilt.forget()
    if disk:
        shutil.rmtree(prebuilt.cache_dir(), ignore_errors=True)


def fixed_cost(course, files: Files, repeat: int) -> tuple[float, ...]:
    """(cold wall, cold cpu, new-process wall, new-process cpu, warm wall, warm cpu) [s] to open
    and close a recording with no frame; warm: the fastest of ``repeat``. The last empty file
    stays (``files.last``)."""
    from pure_courses.telemetry.rerun import RerunSink

    sim = _simulation(course)

    def once() -> tuple[float, float]:
        rrd = files.next("empty")
        t0, c0 = time.perf_counter(), time.process_time()
        RerunSink(sim, str(rrd)).close()
        return time.perf_counter() - t0, time.process_time() - c0

    _clear_caches(disk=True)
    cold = once()
    fresh = []
    for _ in range(max(1, repeat // 3)):
        _clear_caches(disk=False)
        fresh.append(once())
    warm = [once() for _ in range(repeat)]
    best = [min(w for w, _ in runs) for runs in (fresh, warm)]
    return (*cold, best[0], min(c for _, c in fresh), best[1], min(c for _, c in warm))


def _import_time(module: str) -> float:
    """Seconds a new process takes to import ``module`` (after numpy and the package)."""
    code = (
        "import time, numpy, pure_courses.sim; t = time.perf_counter(); "
        f"import {module}; print(time.perf_counter() - t)"
    )
    runs = [
        float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout)
        for _ in range(3)
    ]  # fmt: skip
    return min(runs)


def _command() -> list[str]:
    script = Path(sys.executable).with_name("pure-courses")
    return [str(script)] if script.exists() else [sys.executable, "-m", "pure_courses.cli"]


def cli_runs(name: str, tmp: str, repeat: int) -> tuple[float, float, float, float, float]:
    """(fastest off, fastest on, median off, median on, median paired ratio) [s] of the command
    without and with ``--rerun``."""

    def once(rerun: bool) -> float:
        args = [*_command(), "run", name]
        if rerun:
            args += ["--rerun", str(Path(tmp) / f"cli-{name}.rrd")]
        t0 = time.perf_counter()
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0

    once(False), once(True)  # the prebuilt cache filled, the files in the page cache
    off, on = [], []
    for _ in range(repeat):
        off.append(once(False))
        on.append(once(True))
    paired = statistics.median(b / a for a, b in zip(off, on, strict=True))
    return min(off), min(on), statistics.median(off), statistics.median(on), paired


class _Frames:
    """Observer keeping the frames, to replay them into a sink alone."""

    def __init__(self) -> None:
        self.frames: list = []

    def on_frame(self, frame) -> None:
        self.frames.append(frame)


def sink_alone(course, files: Files, repeat: int) -> tuple[float, float, float, int]:
    """The sink's own process CPU [s] on the recorded frames of a run, without the loop:
    (open, frames, close, number of frames), the fastest of ``repeat``."""
    from pure_courses.telemetry.rerun import RerunSink

    sim = _simulation(course)
    log = _Frames()
    sim.add_observer(log)
    sim.run()
    samples = []
    for _ in range(repeat):
        rrd = files.next("alone")
        c0 = time.process_time()
        sink = RerunSink(sim, str(rrd))
        c1 = time.process_time()
        for f in log.frames:
            sink.on_frame(f)
        c2 = time.process_time()
        sink.close()
        samples.append((c1 - c0, c2 - c1, time.process_time() - c2))
    return (*(min(s[i] for s in samples) for i in range(3)), len(log.frames))


def chunks_in(rrd: Path) -> tuple[int, int]:
    """(recording chunks, blueprint chunks) of the file: what the SDK encodes, compresses and
    lists in the footer one by one (read back after the timed runs)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(rrd))
    data = sum(1 for _ in reader.stream())
    blueprint = sum(1 for store in reader.blueprints() for _ in reader.stream(store=store))
    return data, blueprint


def _pct(on: float, off: float) -> str:
    return f"{100 * (on / off - 1):+.0f}%"


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--courses", nargs="+", default=["braking", "turn-left-0.9", "slalom", "indoor"]
    )
    ap.add_argument("--repeat", type=int, default=11)
    ap.add_argument("--cli-repeat", type=int, default=15, help="runs of each command (table 0)")
    ap.add_argument(
        "--overwrite",
        action="store_true",
        help="record every run over the same file (default: a new file each run)",
    )
    args = ap.parse_args()
    load0 = os.getloadavg()
    tmp_dir = tempfile.TemporaryDirectory()
    tmp = tmp_dir.name
    from pure_courses.telemetry.prebuilt import CACHE_ENV

    os.environ[CACHE_ENV] = str(Path(tmp) / "cache")  # this run's, not the user's
    if args.cli_repeat > 0:
        print(f"the command, with and without --rerun (new processes, {args.cli_repeat} each):")
        print(
            f"{'course':14s} {'off':>7s} {'on':>7s} {'+':>5s} {'median off':>10s} "
            f"{'median on':>9s} {'+':>5s} {'paired':>6s}"
        )
        for name in args.courses:
            a, b, ma, mb, paired = cli_runs(name, tmp, args.cli_repeat)
            print(
                f"{name:14s} {a:6.3f}s {b:6.3f}s {_pct(b, a):>5s} {ma:9.3f}s {mb:8.3f}s "
                f"{_pct(mb, ma):>5s} {100 * (paired - 1):+5.0f}%"
            )
        print()
    print(
        "imports to record, once per process: the telemetry modules "
        f"{_import_time('pure_courses.telemetry.rerun'):.3f} s; rerun "
        f"{_import_time('rerun'):.3f} s (what a process without the prebuilt cache adds)"
    )
    where = "over the same file (--overwrite)" if args.overwrite else "each to a new file"
    print(f"recorded runs: {where}\n")
    print(
        f"{'course':14s} {'sim s':>6s} {'wall off':>8s} {'wall on':>8s} {'wall +':>6s} "
        f"{'paired':>6s} {'cpu off':>8s} {'cpu on':>7s} {'cpu +':>6s} {'main +':>7s} "
        f"{'SDK':>6s} {'MB':>5s} {'MB/sim min':>10s} {'chunks':>7s}"
    )
    fixed, alone = [], []
    with tmp_dir:
        for name in args.courses:
            course = load_course(courses_dir() / f"{name}.yaml")
            files = Files(tmp, args.overwrite)
            one_run(course, None)  # warm caches (designs, imports, the prebuilt chunks)
            one_run(course, files.next(name))
            off, on = [], []
            for _ in range(args.repeat):
                off.append(one_run(course, None))
                on.append(one_run(course, files.next(name)))
            rrd = files.last
            # Load from other processes only ever adds time: the fastest of the repeats is the
            # best estimate of a run's own cost (the paired ratio shows the spread).
            w0, w1 = (min(r[0] for r in runs) for runs in (off, on))
            c0, c1 = (min(r[1] for r in runs) for runs in (off, on))
            m0, m1 = (min(r[2] for r in runs) for runs in (off, on))
            sdk = statistics.median(r[1] - r[2] for r in on)
            paired = statistics.median(b[0] / a[0] for a, b in zip(off, on, strict=True))
            sim_s = on[-1][3]
            size = rrd.stat().st_size / 1e6
            data, blueprint = chunks_in(rrd)
            print(
                f"{name:14s} {sim_s:6.2f} {1e3 * w0:6.1f}ms {1e3 * w1:6.1f}ms {_pct(w1, w0):>6s} "
                f"{100 * (paired - 1):+5.0f}% {1e3 * c0:6.1f}ms {1e3 * c1:5.1f}ms "
                f"{_pct(c1, c0):>6s} {1e3 * (m1 - m0):5.1f}ms {1e3 * sdk:4.1f}ms "
                f"{size:5.2f} {size / (sim_s / 60.0):10.2f} {data:3d}+{blueprint:<3d}"
            )
            cost = fixed_cost(course, files, args.repeat)
            empty = files.last
            fixed.append((name, w0, c0, cost, (*chunks_in(empty), empty.stat().st_size)))
            alone.append((name, c0, sink_alone(course, files, args.repeat)))
    print("\nfixed cost: open and close a recording with no frame (fastest of the repeats)")
    print(
        f"{'course':14s} {'cold wall':>9s} {'cold cpu':>9s} {'new proc.':>9s} {'cpu':>7s} "
        f"{'warm wall':>9s} {'warm cpu':>9s} {'wall/loop':>9s} {'cpu/loop':>9s} {'chunks':>7s} "
        f"{'kB':>5s}"
    )
    for name, w0, c0, (cw, cc, nw, nc, ww, wc), (data, blueprint, size) in fixed:
        print(
            f"{name:14s} {1e3 * cw:7.1f}ms {1e3 * cc:7.1f}ms {1e3 * nw:7.1f}ms {1e3 * nc:5.1f}ms "
            f"{1e3 * ww:7.1f}ms {1e3 * wc:7.1f}ms {100 * ww / w0:8.0f}% {100 * wc / c0:8.0f}% "
            f"{data:3d}+{blueprint:<3d} {size / 1e3:5.0f}"
        )
    print("\nthe sink alone on a run's recorded frames (process CPU, fastest of the repeats):")
    print(f"{'course':14s} {'open ms':>8s} {'µs/frame':>9s} {'close ms':>9s} {'total/loop':>10s}")
    for name, loop_s, (c_open, c_frames, c_close, n) in alone:
        total = c_open + c_frames + c_close
        print(
            f"{name:14s} {1e3 * c_open:8.1f} {1e6 * c_frames / n:9.1f} {1e3 * c_close:9.1f} "
            f"{100 * total / loop_s:9.1f}%"
        )
    load1 = os.getloadavg()
    print(
        f"\nload average (1, 5, 15 min) at the start {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
        f"at the end {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} ({os.cpu_count()} CPUs)"
    )


if __name__ == "__main__":
    main()
