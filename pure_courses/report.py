"""Readable score cards and batch summaries for the terminal (rich)."""

from __future__ import annotations

from rich.console import Console, Group
from rich.markup import escape
from rich.panel import Panel
from rich.table import Table

from pure_courses.outputs import printable
from pure_courses.scoring import METRIC_UNITS, ScoreCard

__all__ = ["card_renderable", "print_card"]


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
    verdict = "[green]completed[/]" if card.completed else f"[red]not completed ({card.reason})[/]"
    head = (
        f"{verdict} in {card.time_s:.2f} s   score [bold]{card.score:.1f}[/] / 100"
        f"   seed {run.get('seed', '?')}   {sens_txt}"
    )
    terms = Table(title="score = 100 × route_completion × Π (1 − penalty)", show_header=True)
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
        for col in ("kind", "t [s]", "x [m]", "y [m]", "detail"):
            inf.add_column(col)
        for i in card.infractions:
            inf.add_row(i.kind, f"{i.t:.2f}", f"{i.x:.2f}", f"{i.y:.2f}", _name(i.detail))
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


def summary_rows(rows: list[dict]) -> list[dict]:
    """Per course × scheme: runs, completion rate, mean time, mean infractions, mean score."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["course"], r["scheme"]), []).append(r)
    out = []
    for (course, scheme), rs in sorted(groups.items()):
        ok = [r for r in rs if r.get("status") == "ok"]
        done = [r for r in ok if str(r.get("completed")) == "True"]
        times = [_num(r["time_s"]) for r in done]
        infr = [_num(r["infractions"]) or 0.0 for r in ok]
        scores = [_num(r["score"]) or 0.0 for r in ok]
        out.append(
            {
                "course": course,
                "scheme": scheme,
                "runs": len(rs),
                "errors": len(rs) - len(ok),
                "completion_rate": len(done) / len(ok) if ok else 0.0,
                "mean_time_s": sum(times) / len(times) if times else None,
                "mean_infractions": sum(infr) / len(infr) if infr else None,
                "mean_score": sum(scores) / len(scores) if scores else None,
            }
        )
    return out


def summary_table(rows: list[dict], title: str = "batch summary") -> Table:
    table = Table(title=title)
    for col in (
        "course",
        "scheme",
        "runs",
        "errors",
        "completed",
        "mean time [s]",
        "infractions",
        "score",
    ):
        table.add_column(col, justify="left" if col in ("course", "scheme") else "right")
    for s in summary_rows(rows):
        table.add_row(
            _name(s["course"]),
            _name(s["scheme"]),
            str(s["runs"]),
            str(s["errors"]),
            f"{100 * s['completion_rate']:.0f} %",
            _fmt(s["mean_time_s"]),
            _fmt(s["mean_infractions"]),
            _fmt(s["mean_score"]),
        )
    return table


def plot_scores(rows: list[dict], path) -> str | None:
    """PNG of the mean score against each swept sensitivity, one line per course and scheme.

    Returns the path written, or None when nothing was swept (a bar chart of the score per
    course is drawn instead, so every batch has its picture).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("status") == "ok"]
    swept = []
    for name in ("nu", "nu_p", "nu_i", "nu_z"):
        for scheme in {r["scheme"] for r in ok}:
            vals = {r[name] for r in ok if r["scheme"] == scheme and r[name] != ""}
            if len(vals) > 1:
                swept.append((scheme, name))
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    if swept:
        for scheme, name in sorted(swept):
            for course in sorted({r["course"] for r in ok}):
                pts: dict[float, list[float]] = {}
                for r in ok:
                    if r["scheme"] == scheme and r["course"] == course and r[name] != "":
                        pts.setdefault(float(r[name]), []).append(float(r["score"]))
                if pts:
                    xs = sorted(pts)
                    ax.plot(xs, [sum(pts[x]) / len(pts[x]) for x in xs], marker="o",
                            label=_plot_text(f"{course} · {scheme} ({name})"))  # fmt: skip
        ax.set_xlabel("sensitivity")
        ax.set_ylabel("mean score (0–100)")
        ax.set_title("score against the swept sensitivity")
    else:
        courses = sorted({r["course"] for r in ok})
        means = [
            sum(float(r["score"]) for r in ok if r["course"] == c)
            / max(1, sum(1 for r in ok if r["course"] == c))
            for c in courses
        ]
        ax.bar([_plot_text(c) for c in courses], means)
        ax.set_ylabel("mean score (0–100)")
        ax.set_title("score per course (nothing swept)")
        ax.tick_params(axis="x", rotation=45)
    ax.set_ylim(0, 105)
    if swept:
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)
