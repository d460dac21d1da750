"""Benchmarks of the language, verification and execution stages (issues 3, 4 and 6).

Cases, each the best of ``--repeat`` runs, wall-clock, through the Python API:

- compile the paper's multi-room task with ``--copies 3`` (target ≤ 50 ms);
- check a 1 MB TDL file (the paper's tasks repeated under fresh names; target ≤ 100 ms);
- verify the multi-room task with ``--copies 3`` (target ≤ 1 s);
- run the single-room task on the Labmate and report the executor's cost per tick and per
  event (the whole tick: supervisor, behaviours, sensors, world).

``--write PATH`` replaces the section between ``<!-- pipeline -->`` markers in PATH (the
automata section, written by ``bench_automata.py``, stays as it is).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import tdlkit
import tdlkit.verify as V
from _sections import replace_section
from tdlkit.run import run

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "examples" / "paper.tdl"
BEGIN, END = "<!-- pipeline -->", "<!-- /pipeline -->"


def best(fn: Callable[[], Any], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def one_megabyte() -> bytes:
    body = PAPER.read_text().split("\n")
    tasks = [ln for ln in body if ":=" in ln and not ln.lstrip().startswith("//")]
    out, i = [], 0
    while sum(len(x) + 1 for x in out) < 1_000_000:
        for t in tasks:
            name, expr = t.split(":=", 1)
            out.append(f"{name.strip()}{i} :={expr}")
        i += 1
    return ("\n".join(out) + "\n").encode()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--write", metavar="PATH")
    args = p.parse_args(argv)
    rows: list[tuple[str, str, str, str]] = []
    prog = tdlkit.load(PAPER)
    task = prog.task("MultiRoom")
    c = task.compile(3)
    t = best(lambda: task.compile(3), args.repeat)
    rows.append(
        (
            "compile MultiRoom, --copies 3",
            f"{c.automaton.num_states:,} states",
            f"{t * 1e3:.1f} ms",
            "≤ 50 ms",
        )
    )
    src = one_megabyte()
    t = best(lambda: tdlkit.parse(src, "big.tdl"), args.repeat)
    rows.append(("check a 1 MB file", f"{len(src):,} bytes", f"{t * 1e3:.1f} ms", "≤ 100 ms"))
    t = best(lambda: V.verify(prog, "MultiRoom", copies=3), max(1, args.repeat // 2))
    rows.append(("verify MultiRoom, --copies 3", "compile included", f"{t * 1e3:.0f} ms", "≤ 1 s"))
    runs = [
        run(
            prog,
            "Agent",
            world="grasp-lab",
            platform="labmate",
            seed=s,
            max_time=200,
            sample_every=0,
        )
        for s in range(3)
    ]
    # A run without samples keeps no per-tick log: its ticks are its simulated time over dt.
    ticks = sum(round(r.summary["sim_time"] / 0.1) + 1 for r in runs)
    events = sum(len(r.trace) for r in runs)
    t = sum(
        best(
            lambda s=s: run(
                prog,
                "Agent",
                world="grasp-lab",
                platform="labmate",
                seed=s,
                max_time=200,
                sample_every=0,
            ),
            1,
        )
        for s in range(3)
    )
    rows.append(
        (
            "run Agent on the Labmate (3 seeds)",
            f"{ticks:,} ticks, {events:,} events",
            f"{t / ticks * 1e6:.0f} µs per tick",
            "—",
        )
    )
    table = "| case | size | time | target |\n|---|---|---:|---|\n" + "\n".join(
        f"| {a} | {b} | {c_} | {d} |" for a, b, c_, d in rows
    )
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    text = (
        f"{BEGIN}\n## Language, verification and execution\n\nProduced by "
        f"`python bench/bench_pipeline.py --write docs/benchmarks.md` on "
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC (load average {load}, {os.cpu_count()} "
        f"cores, Python {platform.python_version()}); best of {args.repeat} runs, "
        f"wall-clock, through the Python API.\n\n{table}\n{END}\n"
    )
    print(text)
    if args.write:
        replace_section(args.write, BEGIN, END, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
