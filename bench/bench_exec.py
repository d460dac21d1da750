"""Benchmarks of the executor (issue 4): the core's cost per event, and a 100-behaviour
network ticked from Python against py_trees on the same shape.

1. ``cargo run --release -p tdlkit-exec --example bench_events``: nanoseconds per event
   through ``Supervisor::report`` / ``next_own_move`` / ``take``, replaying real executor
   traces of the campaign tasks (monolithic and hybrid supervisors) and of the 100-way
   network (hybrid), plus the Rust-only cost of one executor tick of the network.
2. The network, ticked one tick per Python call, same number of ticks for both:

   - py_trees 2.6.0: ``Sequence(memory=True)[Parallel(SuccessOnAll)[100 × TickCounter],
     TickCounter]`` (103 nodes), ``tree.tick()``;
   - tdlkit: ``Network`` of ``bench/network.tdl``, ``(Wait || … ×100) ; Wait`` (101
     behaviours, 2 operators folded into 100 binary nodes), which does not compile as one
     automaton and runs as a hybrid supervisor; ``Runner.tick()``, and ``Runner.advance(t)``
     with ``t`` one ``dt`` further each call. The whole executor tick is in the time:
     supervisor, 101 behaviour steps, trace and supervisor log, world step.

   The 100 parallel leaves of both trees keep running for the whole measurement
   (durations longer than the run), so each tick visits all of them; the last leaf, after
   the parallel node, never starts. Best of ``--repeat`` runs, wall-clock.

Needs py_trees (``pip install -e '.[bench]'``). ``--write PATH`` replaces the section
between ``<!-- exec -->`` markers in PATH, leaving the rest of the file as it is.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

import py_trees

import tdlkit
from _sections import replace_section
from tdlkit import _core, data

ROOT = Path(__file__).resolve().parent.parent
NETWORK = ROOT / "bench" / "network.tdl"
WORLD = data.worlds_dir() / "grasp-lab.toml"
BEGIN, END = "<!-- exec -->", "<!-- /exec -->"
LEAVES = 100


def rust_core(events: int, ticks: int) -> tuple[str, list[dict[str, Any]]]:
    cmd = [
        "cargo",
        "run",
        "--quiet",
        "--release",
        "-p",
        "tdlkit-exec",
        "--example",
        "bench_events",
        "--",
        "--events",
        str(events),
        "--ticks",
        str(ticks),
    ]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return " ".join(cmd), [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def py_trees_tree(duration: int) -> tuple[py_trees.trees.BehaviourTree, int]:
    success = py_trees.common.Status.SUCCESS
    leaves = [
        py_trees.behaviours.TickCounter(
            name=f"W{i + 1}", duration=duration, completion_status=success
        )
        for i in range(LEAVES)
    ]
    par = py_trees.composites.Parallel(
        name="All", policy=py_trees.common.ParallelPolicy.SuccessOnAll(), children=leaves
    )
    last = py_trees.behaviours.TickCounter(
        name="Last", duration=duration, completion_status=success
    )
    root = py_trees.composites.Sequence(name="Root", memory=True, children=[par, last])
    tree = py_trees.trees.BehaviourTree(root)
    nodes = sum(1 for _ in root.iterate())
    return tree, nodes


def time_py_trees(ticks: int, repeat: int) -> tuple[float, int]:
    best = float("inf")
    nodes = 0
    for _ in range(repeat):
        tree, nodes = py_trees_tree(ticks + 10)
        tree.tick()  # first tick: initialises every node
        t0 = time.perf_counter()
        for _ in range(ticks):
            tree.tick()
        best = min(best, time.perf_counter() - t0)
        assert tree.root.status == py_trees.common.Status.RUNNING
    return best / ticks, nodes


def runner(prog: tdlkit.Program, sample_every: int) -> _core.Runner:
    r = _core.Runner(
        prog._inner,
        "Network",
        str(WORLD),
        "labmate",
        max_time=1e9,
        hybrid=True,
        sample_every=sample_every,
    )
    assert r.hybrid
    return r


def time_tdl(ticks: int, repeat: int, sample_every: int, advance: bool) -> float:
    prog = tdlkit.load(NETWORK)
    best = float("inf")
    for _ in range(repeat):
        r = runner(prog, sample_every)
        r.tick()  # first tick: the supervisor starts the 100 parallel behaviours
        if advance:
            dt = 0.1
            t = r.time
            t0 = time.perf_counter()
            for _ in range(ticks):
                t += dt
                r.advance(t)
            elapsed = time.perf_counter() - t0
        else:
            t0 = time.perf_counter()
            for _ in range(ticks):
                r.tick()
            elapsed = time.perf_counter() - t0
        best = min(best, elapsed)
        done = r.finish()
        assert done["summary"]["status"] == "timeout" and done["summary"]["events"] == LEAVES
        # Every tick ran (without samples the run keeps no per-tick supervisor log).
        assert abs(done["summary"]["sim_time"] - (ticks + 1) * 0.1) < 1e-3, done["summary"]
    return best / ticks


def version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "?"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--ticks", type=int, default=2000)
    p.add_argument("--events", type=int, default=2_000_000)
    p.add_argument("--write", metavar="PATH")
    args = p.parse_args(argv)

    cmd, core = rust_core(args.events, args.ticks * 5)
    rows = []
    for c in core:
        if c["bench"] == "events":
            size = f"{c['trace']} events per run, {c['events']:,} replayed"
            rows.append((f"{c['task']}, {c['form']}", size, f"{c['ns_per_event']:.0f} ns"))
    idle = next(c for c in core if c["bench"] == "idle")
    tick = next(c for c in core if c["bench"] == "tick")
    core_table = "| task, supervisor | trace | per event |\n|---|---|---:|\n" + "\n".join(
        f"| {a} | {b} | {c} |" for a, b, c in rows
    )

    pt, nodes = time_py_trees(args.ticks, args.repeat)
    tdl = time_tdl(args.ticks, args.repeat, sample_every=0, advance=False)
    tdl_adv = time_tdl(args.ticks, args.repeat, sample_every=0, advance=True)
    tdl_samples = time_tdl(args.ticks, args.repeat, sample_every=1, advance=False)
    net = [
        (f"py_trees {version('py_trees')}, `tree.tick()`", f"{nodes} nodes", pt, "—"),
        ("tdlkit hybrid, `Runner.tick()`", "101 behaviours", tdl, f"{pt / tdl:.0f}×"),
        ("tdlkit hybrid, `Runner.advance(t)`", "101 behaviours", tdl_adv, f"{pt / tdl_adv:.0f}×"),
        (
            "tdlkit hybrid, `Runner.tick()`, robot samples every tick (`sample_every=1`)",
            "101 behaviours",
            tdl_samples,
            f"{pt / tdl_samples:.0f}×",
        ),
    ]
    net_table = "| implementation | network | per tick | py_trees / tdlkit |\n|---|---|---:|---:|\n"
    net_table += "\n".join(f"| {a} | {b} | {t * 1e6:.1f} µs | {r} |" for a, b, t, r in net)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    text = (
        f"{BEGIN}\n## Executor: events and a 100-behaviour network\n\n"
        f"Produced by `python bench/bench_exec.py --write docs/benchmarks.md` on "
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC (load average {load}, {os.cpu_count()} "
        f"cores, commit {commit}, Python {platform.python_version()}, {rustc}, "
        f"tdlkit {version('tdlkit')}, py_trees {version('py_trees')}).\n\n"
        f"**The core** (`{cmd}`): a real run's trace replayed on fresh supervisors "
        f"(controllable entries as the supervisor's own moves, ε-moves included, uncontrollable "
        f"ones as `report`); target ≤ 1 µs per event.\n\n{core_table}\n\n"
        f"An idle hybrid supervisor of the network answers `next_own_move` in "
        f"{idle['ns_per_call']:.0f} ns; one executor tick of the network costs "
        f"{tick['us_per_tick']:.1f} µs in Rust alone ({tick['ticks']:,} ticks).\n\n"
        f"**The network from Python**: {args.ticks:,} ticks after a first one, one tick per "
        f"Python call, the 100 parallel leaves running throughout, best of {args.repeat}; "
        f"target ≥ 50× "
        f"py_trees.\n\n{net_table}\n{END}\n"
    )
    print(text)
    if args.write:
        replace_section(args.write, BEGIN, END, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
