"""Simulator throughput (issues 4, 14): a 24-sonar cone ring at ≥ 100k steps/s per core,
and the `hw1996` ring fired one transducer at a time at ≥ 50k.

Runs the Rust example `bench_sonar` (a Robuter wandering in `aalborg-d1`; one step is 0.1 s
of motion with contact checks plus all 24 sonar cones) a few times and keeps the best.
There is no peer in the same run: no simulator of this field ships a sonar cone model we
could call from here (Stage and Gazebo are separate programs with their own loops), so the
table states the target instead.

``--write PATH`` replaces the section between ``<!-- sim -->`` markers in PATH.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

from _sections import replace_section

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- sim -->", "<!-- /sim -->"
LINE = re.compile(
    r"(?P<steps>\d+) steps, (?P<cones>\d+) sonar cones, (?P<segs>\d+) segments, "
    r"profile (?P<profile>\S+): "
    r"(?P<rate>[\d.]+) steps/s \((?P<us>[\d.]+) µs/step\)"
)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--write", metavar="PATH")
    args = p.parse_args(argv)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    cmd = [
        "cargo",
        "run",
        "--quiet",
        "--release",
        "-p",
        "tdlkit-sim",
        "--example",
        "bench_sonar",
        "--",
        str(args.steps),
    ]
    profile = ROOT / "python" / "tdlkit" / "data" / "profiles" / "hw1996.toml"
    rows = []
    for extra, what, target in [
        ([], "idealised ring: all cones every step", "≥ 100,000 steps/s per core"),
        (
            [str(profile.relative_to(ROOT))],
            "`hw1996` ring: one cone per 29 ms, 3-4 a step",
            "≥ 50,000 steps/s per core",
        ),
    ]:
        best: dict[str, str] | None = None
        for _ in range(args.repeat):
            out = subprocess.run(
                cmd + extra, cwd=ROOT, check=True, capture_output=True, text=True
            ).stdout
            m = LINE.search(out)
            if m is None:
                raise SystemExit(f"unexpected output of bench_sonar: {out!r}")
            if best is None or float(m["rate"]) > float(best["rate"]):
                best = m.groupdict()
        assert best is not None
        rows.append(
            f"| Robuter, {best['cones']} sonar cones, {what}, aalborg-d1 ({best['segs']} "
            f"segments) | {int(best['steps']):,} | {float(best['rate']):,.0f} "
            f"| {float(best['us']):.2f} µs | {target} |"
        )
    row = "\n".join(rows)
    print(row)
    if args.write:
        stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        text = "\n".join(
            [
                BEGIN,
                "## Simulator",
                "",
                f"Produced by `python bench/bench_sim.py --write docs/benchmarks.md` on {stamp} "
                f"(load average at the start {load}, {os.cpu_count()} cores, Python "
                f"{platform.python_version()}): `{' '.join(cmd[:8])} -- {args.steps}`, best of "
                f"{args.repeat}, one core, each row (the second with the profile file as the "
                "example's second argument). A step is 0.1 s of motion (substeps, contact) and "
                "a sonar read.",
                "",
                "| robot and world | steps | steps/s | per step | target |",
                "|---|---:|---:|---:|---|",
                row,
                END,
            ]
        )
        replace_section(args.write, BEGIN, END, text)
        print(f"wrote {args.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
