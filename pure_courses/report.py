"""Readable score cards and batch summaries for the terminal (rich)."""

from __future__ import annotations

import itertools
import math

from rich import box
from rich.console import Console, Group
from rich.markup import escape
from rich.panel import Panel
from rich.table import Table

from pure_courses.outputs import printable
from pure_courses.scoring import METRIC_UNITS, ScoreCard

__all__ = [
    "card_renderable",
    "plot_scores",
    "print_card",
    "summary_markdown",
    "summary_rows",
    "summary_table",
    "write_summary",
]


def _name(value) -> str:
    """A user-given name for a rich cell: control characters escaped, no markup read into it."""
    return escape(printable(value))


def _plot_text(value) -> str:
    """A user-given name for a matplotlib label: escaped, and no ``$`` read as mathtext."""
    return printable(value).replace("$", r"\$")


def _fmt(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.3f}" if abs(value) < 100 else f"{value:.1f}"
    return str(value)


def card_renderable(card: ScoreCard) -> Panel:
    """The score card as a rich panel: verdict, score with its terms, metrics, infractions."""
    run = card.run
    title = " · ".join(_name(run.get(k, "?")) for k in ("course", "rider", "scheme"))
    sens = run.get("sensitivities") or {}
    sens_txt = ", ".join(f"{k}={v:g}" for k, v in sens.items())
    switches = run.get("scheme_changes") or []  # practice's live scheme switches (C)
    if switches:
        sens_txt += "\nscheme switched to " + ", ".join(
            f"{c['scheme']} at {c['t']:.2f} s" for c in switches
        )
    status = card.status
    verdict = f"[red]{status}[/]" + ("" if card.reason == status else f" ({card.reason})")
    if status == "completed":
        verdict = "[green]completed[/]"
    head = (
        f"{verdict} in {card.time_s:.2f} s   score [bold]{card.score:.1f}[/] / 100"
        f"   seed {run.get('seed', '?')}   {sens_txt}"
    )
    terms = Table(
        title="score = 100 × route_completion × Π (1 − penalty) × failure_factor", show_header=True
    )
    terms.add_column("term")
    terms.add_column("factor", justify="right")
    for name, factor in card.terms.items():
        terms.add_row(name, f"{factor:.4f}")
    metrics = Table(title="metrics", show_header=True)
    metrics.add_column("metric")
    metrics.add_column("value", justify="right")
    metrics.add_column("unit")
    for name, value in card.metrics.items():
        metrics.add_row(name, _fmt(value), METRIC_UNITS.get(name, ""))
    parts: list = [head, terms, metrics]
    if card.infractions:
        inf = Table(title="infractions", show_header=True)
        for col in ("kind", "t [s]", "x [m]", "y [m]", "impact [m/s]", "detail"):
            just = "left" if col in ("kind", "detail") else "right"
            inf.add_column(escape(col), justify=just)  # "[s]" is not rich markup
        for i in card.infractions:
            impact = f"{i.value:.2f}" if i.kind == "wall_contact" else "—"
            inf.add_row(i.kind, f"{i.t:.2f}", f"{i.x:.2f}", f"{i.y:.2f}", impact, _name(i.detail))
        parts.append(inf)
    else:
        parts.append("no infractions")
    return Panel(Group(*parts), title=title)


def print_card(card: ScoreCard, console: Console | None = None) -> None:
    (console or Console()).print(card_renderable(card))


def _num(v) -> float | None:
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


SWEEP_KEYS = ("nu", "nu_p", "nu_i", "nu_z")
FAILED = ("fall", "timeout", "stopped", "quit")
_MARKERS = {"fall": "X", "timeout": "v", "stopped": "s", "quit": "d"}


def _ok(rows: list[dict]) -> list[dict]:
    return [r for r in rows if r.get("status") == "ok"]


def run_status(row: dict) -> str:
    """A batch row's run status (``run_status``; older rows: from ``completed``/``reason``)."""
    status = row.get("run_status") or ""
    if status:
        return str(status)
    if str(row.get("completed")) == "True":
        return "completed"
    reason = str(row.get("reason", ""))
    return {"fall": "fall", "timeout": "timeout"}.get(reason, "quit")


def swept_keys(rows: list[dict]) -> list[str]:
    """The sensitivities that take more than one value within some course × rider × scheme."""
    out = []
    for name in SWEEP_KEYS:
        values: dict[tuple, set] = {}
        for r in _ok(rows):
            v = _num(r.get(name))
            if v is not None:
                values.setdefault((r["course"], r["rider"], r["scheme"]), set()).add(v)
        if any(len(v) > 1 for v in values.values()):
            out.append(name)
    return out


def _mean_sd(values: list[float]) -> tuple[float | None, float | None]:
    if not values:
        return None, None
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0
    return m, (sum((v - m) ** 2 for v in values) / (len(values) - 1)) ** 0.5


def summary_rows(rows: list[dict]) -> list[dict]:
    """Per course × rider × scheme × value of every swept key: runs, errors, completion rate,
    failures by status, score mean, sample sd and min, and the time of the completed runs [s]
    (mean and sd)."""
    swept = swept_keys(rows)
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        values = tuple(_num(r.get(k)) for k in swept)
        groups.setdefault((r["course"], r["rider"], r["scheme"], values), []).append(r)

    def order(item):
        (course, rider, scheme, values), _ = item
        return course, rider, scheme, tuple(-1.0 if v is None else v for v in values)

    out = []
    for (course, rider, scheme, values), rs in sorted(groups.items(), key=order):
        ok = _ok(rs)
        statuses = [run_status(r) for r in ok]
        scores = [_num(r["score"]) or 0.0 for r in ok]
        times = [_num(r["time_s"]) for r, st in zip(ok, statuses, strict=True) if st == "completed"]
        score_m, score_sd = _mean_sd(scores)
        time_m, time_sd = _mean_sd([t for t in times if t is not None])
        out.append(
            {
                "course": course,
                "rider": rider,
                "scheme": scheme,
                **dict(zip(swept, values, strict=True)),
                "runs": len(rs),
                "errors": len(rs) - len(ok),
                "completion_rate": statuses.count("completed") / len(ok) if ok else 0.0,
                **{k: statuses.count(k) for k in FAILED},
                "score_mean": score_m,
                "score_sd": score_sd,
                "score_min": min(scores) if scores else None,
                "time_mean_s": time_m,
                "time_sd_s": time_sd,
            }
        )
    return out


def _pm(mean, sd, digits: int) -> str:
    return "—" if mean is None else f"{mean:.{digits}f} ± {sd:.{digits}f}"


def summary_cells(
    rows: list[dict], compact: bool = False
) -> tuple[list[str], list[list[str]], dict[str, str]]:
    """Header, text cells and shared names of the batch summary (fixed decimals: sensitivities
    2, score 1, time 2), shared by the terminal table and ``summary.md``.

    ``compact`` (the terminal's): a rider or scheme shared by every row leaves the columns for the
    returned ``{key: name}`` (the title's), and errors and failures by status share one column
    (``fall 1 · error 2``, ``—`` for none); otherwise every column, and no shared names."""
    swept = swept_keys(rows)
    summary = summary_rows(rows)
    shared = {}
    if compact:
        shared = {
            k: summary[0][k] for k in ("rider", "scheme") if len({s[k] for s in summary}) == 1
        }
    names = [k for k in ("course", "rider", "scheme") if k not in shared]
    if compact:
        header = [*names, *swept, "runs", "done", "failed", "score ± sd", "min", "time [s] ± sd"]
    else:
        header = [
            *names, *swept, "runs", "errors", "completed",
            *FAILED, "score mean ± sd", "score min", "time [s] mean ± sd (completed)",
        ]  # fmt: skip
    cells = []
    for s in summary:
        if compact:
            failed = [f"{k} {s[k]}" for k in FAILED if s[k]] + (
                [f"error {s['errors']}"] if s["errors"] else []
            )
            counts = [f"{100 * s['completion_rate']:.0f} %", " · ".join(failed) or "—"]
        else:
            counts = [
                str(s["errors"]),
                f"{100 * s['completion_rate']:.0f} %",
                *(str(s[k]) for k in FAILED),
            ]
        cells.append(
            [
                *(s[k] for k in names),
                *("—" if s[k] is None else f"{s[k]:.2f}" for k in swept),
                str(s["runs"]),
                *counts,
                _pm(s["score_mean"], s["score_sd"], 1),
                "—" if s["score_min"] is None else f"{s['score_min']:.1f}",
                _pm(s["time_mean_s"], s["time_sd_s"], 2),
            ]
        )
    return header, cells, shared


def summary_table(rows: list[dict], title: str = "batch summary", compact: bool = False) -> Table:
    """The batch summary as a rich table (see :func:`summary_cells`); ``compact`` for a
    terminal: the shared rider or scheme in the title and no column rules, so the default batch
    fits 80 columns (``summary.txt`` and ``summary.md`` keep every column)."""
    header, cells, shared = summary_cells(rows, compact)
    if shared:
        title += " · " + " · ".join(f"{k} {printable(v)}" for k, v in shared.items())
    table = Table(
        title=escape(title), **({"box": box.SIMPLE_HEAD, "pad_edge": False} if compact else {})
    )
    for col in header:
        just = "left" if col in ("course", "rider", "scheme") else "right"
        table.add_column(escape(col), justify=just, overflow="fold")  # "[s]": not markup
    for row in cells:
        table.add_row(*(_name(c) for c in row))  # user-given names: escaped, no markup
    return table


def print_wide(console: Console, renderable) -> None:
    """Print ``renderable`` at its natural width when the console is narrower (a table squashed
    into narrow columns cannot be read; one wrapped by the terminal still can)."""
    width = console.measure(renderable, options=console.options.update(max_width=1000)).maximum
    if width > console.width:
        console = Console(file=console.file, width=width)
    console.print(renderable)


SUMMARY_NOTE = (
    "score: 100 × route completion × Π(1 − penalty) × failure factor (fall 0.5, timeout 0.7); "
    "sd is the sample standard deviation over the group's runs (seeds); time counts completed "
    "runs only; fall/timeout/stopped/quit count runs by status."
)


def summary_markdown(rows: list[dict], title: str = "Batch summary") -> str:
    """The batch summary as a Markdown table (``summary.md``)."""
    header, cells, _ = summary_cells(rows)
    right = [c not in ("course", "rider", "scheme") for c in header]
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |"]
    lines.append("|" + "|".join("---:" if r else "---" for r in right) + "|")
    lines += [
        "| " + " | ".join(printable(c).replace("|", "\\|") for c in row) + " |" for row in cells
    ]
    return "\n".join([*lines, "", SUMMARY_NOTE, ""])


def write_summary(rows: list[dict], out_dir, title: str, console: Console | None = None) -> dict:
    """Print the batch summary and write ``summary.txt``, ``summary.md`` and ``scores.png`` in
    ``out_dir``; returns their paths."""
    from pathlib import Path

    out = Path(out_dir)
    table = summary_table(rows, title=title)
    print_wide(console or Console(), summary_table(rows, title=title, compact=True))
    with (out / "summary.txt").open("w") as fh:
        Console(file=fh, width=160).print(table)
        fh.write(SUMMARY_NOTE + "\n")
    (out / "summary.md").write_text(summary_markdown(rows, title))
    png = plot_scores(rows, out / "scores.png")
    return {"txt": out / "summary.txt", "md": out / "summary.md", "png": png}


def plot_scores(rows: list[dict], path) -> str:
    """PNG of the score against each swept key: one panel per key that varies, one line per
    course × rider × scheme (the mean over the group's runs with sd error bars), and every failed
    run as a marker of its status. With nothing swept: one bar per course × rider × scheme."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = _ok(rows)
    swept = swept_keys(rows)
    lines = sorted({(r["course"], r["rider"], r["scheme"]) for r in ok})
    n = max(1, len(swept))
    legend_rows = math.ceil((len(lines) + len(FAILED)) / 2)
    legend_in = 0.2 + 0.17 * legend_rows  # [in] of figure height under the panels
    fig, axes = plt.subplots(
        1, n, figsize=(max(8.0, 6.0 * n), 4.4 + legend_in), dpi=110, squeeze=False
    )
    cmap = plt.get_cmap("tab20" if len(lines) > 10 else "tab10")
    colours = [cmap(k % cmap.N) for k in range(max(1, len(lines)))]
    used_status: set[str] = set()
    for ax, name in zip(axes[0], swept or [None], strict=True):
        if name is None:
            labels = [_plot_text(" · ".join(line)) for line in lines]
            stats = [
                _mean_sd(
                    [
                        _num(r["score"]) or 0.0
                        for r in ok
                        if (r["course"], r["rider"], r["scheme"]) == line
                    ]
                )
                for line in lines
            ]
            ax.bar(range(len(lines)), [m or 0.0 for m, _ in stats],
                   yerr=[sd or 0.0 for _, sd in stats], capsize=4, color=colours[0])  # fmt: skip
            ax.set_xticks(range(len(lines)), labels, rotation=30, ha="right", fontsize=7)
            ax.set_title("score per course · rider · scheme (nothing swept)")
        else:
            values = sorted({v for r in ok if (v := _num(r.get(name))) is not None})
            step = min((b - a for a, b in itertools.pairwise(values)), default=1.0)
            for k, line in enumerate(lines):
                colour = colours[k % len(colours)]
                dodge = (k - (len(lines) - 1) / 2) * 0.08 * step / max(1, len(lines))
                pts: dict[float, list[float]] = {}
                for r in ok:
                    v = _num(r.get(name))
                    if (r["course"], r["rider"], r["scheme"]) != line or v is None:
                        continue
                    score = _num(r["score"]) or 0.0
                    pts.setdefault(v, []).append(score)
                    status = run_status(r)
                    if status != "completed":
                        used_status.add(status)
                        ax.scatter([v + dodge], [score], marker=_MARKERS.get(status, "o"), s=46,
                                   facecolors="none" if status == "quit" else colour,
                                   edgecolors=colour, zorder=3)  # fmt: skip
                if not pts:  # a scheme without this key: its mean as a dashed reference
                    own = [_num(r["score"]) or 0.0 for r in ok
                           if (r["course"], r["rider"], r["scheme"]) == line]  # fmt: skip
                    if own:
                        ax.axhline(_mean_sd(own)[0], color=colour, ls="--", lw=1.2,
                                   label=_plot_text(" · ".join(line)) + f" (no {name}: mean)")  # fmt: skip
                    continue
                xs = sorted(pts)
                stats = [_mean_sd(pts[x]) for x in xs]
                ax.errorbar([x + dodge for x in xs], [m for m, _ in stats], yerr=[sd for _, sd in stats], marker="o",
                            ms=4, capsize=3, color=colour, label=_plot_text(" · ".join(line)))  # fmt: skip
            unit = " [1/s]" if name == "nu_i" else ""
            ax.set_xlabel(f"{name}{unit}")
            ax.set_title(f"score against {name}")
        ax.set_ylim(0, 105)
        ax.set_ylabel("score (0–100): mean ± sd")
        ax.grid(alpha=0.3)
    handles, labels = [], []
    for ax in axes[0]:
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    for status in FAILED:
        if status in used_status:
            handles.append(plt.Line2D([], [], ls="", marker=_MARKERS[status], color="0.3"))
            labels.append(f"one run, status {status}")
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=7, frameon=False)
        fig.tight_layout(rect=(0, legend_in / fig.get_figheight(), 1, 1))
    else:
        fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)
