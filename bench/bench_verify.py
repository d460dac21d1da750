"""Benchmarks: `tdl verify` by the compositional method against the monolithic one on the
same tasks, in the same run (docs/verify.md, "Verification at scale").

Tasks: the 101-behaviour network `bench/network.tdl` task Quick, the paper's MultiRoom
(`examples/paper.tdl`) with `--copies` 3, 5 and 8, and the blocking wide `||` of
`bench/conflict.tdl` (its witness expanded through the abstractions). Each method runs as its own
`tdl verify --format json` child process (wall clock of the whole command, the best of
``--repeat`` for the compositional one, one run for the monolithic one, which is stopped
after ``--timeout`` seconds). The table gives the answer (blocking or not, errors and
warnings), the states of the abstracted (compositional) or flat (monolithic) automaton and
the largest automaton built on the way.

Usage::

    python bench/bench_verify.py                        # table to stdout
    python bench/bench_verify.py --write docs/benchmarks.md
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_automata as BA
from _sections import replace_section

BEGIN, END = "<!-- verify-scale -->", "<!-- /verify-scale -->"
ROOT = Path(__file__).resolve().parent.parent
TDL = str(Path(sys.executable).parent / "tdl")


@dataclass
class Run:
    """One `tdl verify` command."""

    seconds: float | None
    outcome: str
    states: int | None = None
    largest: int | None = None


def verify(file: str, task: str, copies: int, method: str, timeout: float, repeat: int) -> Run:
    cmd = [TDL, "verify", file, "--task", task, "--copies", str(copies)]
    cmd += ["--method", method, "--format", "json"]
    best: Run | None = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
        except subprocess.TimeoutExpired:
            return Run(None, f"stopped after {timeout:.0f} s")
        dt = time.perf_counter() - t0
        if p.returncode not in (0, 1) or not p.stdout.strip().startswith("{"):
            code = "E0020" if "E0020" in p.stderr else f"exit {p.returncode}"
            return Run(dt, f"{code} after {dt:.2f} s")
        r = json.loads(p.stdout)
        kinds = [f["kind"] for f in r["findings"]]
        errs = sum(f["severity"] == "error" for f in r["findings"])
        warns = sum(f["severity"] == "warning" for f in r["findings"])
        blocking = any(k in ("deadlock", "livelock", "blocking") for k in kinds)
        traces = [
            len(f["trace"])
            for f in r["findings"]
            if f["kind"] in ("deadlock", "livelock", "blocking") and "untraced" not in f
        ]
        witness = f", witness of {min(traces)} events" if traces else ""
        run = Run(
            dt,
            f"{'blocking' if blocking else 'nonblocking'}, {errs} error(s), {warns} warning(s)"
            + witness,
            r["states"],
            r["largest"],
        )
        if best is None or (run.seconds or 0) < (best.seconds or 0):
            best = run
    assert best is not None
    return best


def table(rows: list[tuple[str, str, Run]]) -> str:
    lines = [
        "| task | method | time (s) | answer | states | largest automaton built |",
        "|---|---|---:|---|---:|---:|",
    ]
    for task, method, r in rows:
        s = f"{r.seconds:.2f}" if r.seconds is not None and r.states is not None else "—"
        st = f"{r.states:,}" if r.states is not None else "—"
        lg = f"{r.largest:,}" if r.largest is not None else "—"
        lines.append(f"| {task} | {method} | {s} | {r.outcome} | {st} | {lg} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--write", metavar="PATH", help="replace this section in PATH")
    parser.add_argument("--repeat", type=int, default=3, help="compositional repeats")
    parser.add_argument("--timeout", type=float, default=60.0, help="monolithic time limit")
    args = parser.parse_args(argv)
    load_start = BA._loadavg()
    command = "python bench/bench_verify.py" + (
        " " + shlex.join(sys.argv[1:]) if len(sys.argv) > 1 else ""
    )
    plan = [("bench/network.tdl", "Quick", 3)] + [
        ("examples/paper.tdl", "MultiRoom", k) for k in (3, 5, 8)
    ]
    plan.append(("bench/conflict.tdl", "Conflict", 3))
    rows: list[tuple[str, str, Run]] = []
    for file, task, k in plan:
        name = f"{task} (`{file}`, --copies {k})"
        for method, repeat in (("compositional", args.repeat), ("monolithic", 1)):
            r = verify(file, task, k, method, args.timeout, repeat)
            rows.append((name, method, r))
            print(table(rows[-1:]).splitlines()[-1], flush=True)
    info = BA.machine_info()
    machine = "\n".join(f"- {k}: {v}" for k, v in info.items())
    when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    text = f"""{BEGIN}
## Verification at scale: `tdl verify --method compositional`

Produced by `{command}` on {when}. Each row is one `tdl verify --format json` command
(wall clock, process start included; compositional the best of {args.repeat}, monolithic one
run, stopped after {args.timeout:.0f} s). "states" is the abstracted task's automaton
(compositional) or the flat automaton (monolithic); "largest" the largest automaton built
on the way (compositional: one composition step before its abstraction). The
compositional method answers nonblocking, reachable success and the `::` bound only, and
lists what it leaves unanswered (docs/verify.md); a blocking answer beyond the flat limit
carries a witness expanded back through the abstractions (its length in events is given;
the monolithic one is the shortest).

Machine (shared: other engineers' jobs ran beside this one):

- load average (1, 5, 15 min), start of run: {load_start}
{machine}

{table(rows)}
{END}
"""
    if args.write:
        replace_section(args.write, BEGIN, END, text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
