"""Terminal output of campaigns: a live progress bar and the summary table (rich)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table


@contextlib.contextmanager
def campaign_progress(enabled: bool = True) -> Iterator[Callable[[dict[str, Any], int, int], None]]:
    """A callback for :func:`tdlkit.experiment.run_campaign` that draws runs done, the
    success rate so far and the time left."""
    if not enabled:
        yield lambda row, done, total: None
        return
    ok = [0, 0]
    with Progress(
        TextColumn("[bold]runs"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TextColumn("success {task.fields[rate]}"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as bar:
        task = bar.add_task("runs", total=None, rate="-")

        def on_row(row: dict[str, Any], done: int, total: int) -> None:
            ok[1] += 1
            ok[0] += row["status"] == "success"
            bar.update(task, completed=done, total=total, rate=f"{ok[0] / ok[1]:.0%}")

        yield on_row


def print_summary(groups: Sequence[dict[str, Any]], console: Console | None = None) -> None:
    """The per-series table: runs, success rate with its 95 % interval, the rate among
    runs that could succeed (goal not occupied) where some could not, causes, means."""
    # Off a terminal (pipes, CI logs) keep the table readable instead of squeezing it.
    c = console or Console()
    if not c.is_terminal:
        c = Console(width=160)
    t = Table(title="tdl experiment", show_lines=False)
    for col in (
        "series",
        "preset",
        "platform",
        "runs",
        "success",
        "95 % CI",
        "feasible",
        "failure causes",
        "mean time [s]",
        "mean path [m]",
    ):
        t.add_column(col, justify="right" if col in ("runs", "success", "feasible") else "left")
    for g in groups:
        lo, hi = g["ci95"]
        causes = ", ".join(f"{k} {v}" for k, v in list(g["failure_causes"].items())[:4])
        t.add_row(
            g["series"],
            g["preset"],
            g["platform"],
            str(g["runs"]),
            f"{g['success_rate']:.0%}",
            f"[{lo:.0%}, {hi:.0%}]",
            # Success among the runs whose goal was not occupied (all runs of most series).
            "-"
            if g["feasible_runs"] == g["runs"]
            else f"{g['feasible_success_rate']:.0%} of {g['feasible_runs']}",
            causes or "-",
            f"{g['mean_sim_time']:.1f}",
            f"{g['mean_path_length']:.1f}",
        )
    c.print(t)


__all__ = ["campaign_progress", "print_summary"]
