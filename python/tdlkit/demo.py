"""The main job (``make demo``): the paper's room-to-room delivery robot.

The multi-room task of the paper's section 4.1,

    Agent := Init ; (Bumper # (Plan<goal_i, door_i> :: ((GoTo(goal_i) ; Servo(door_i)) # Detect)))

is parsed, checked for the Robuter, compiled into its supervisor, and run in the
``aalborg-d1`` world (room D1-105 and its doorway to the hallway, Figures 12–13). The run's
summary is printed and its files go to ``out/demo/``: ``summary.json``, ``trace.jsonl``,
``run.mcap`` (open it in Foxglove) and ``figure.png`` / ``figure.pdf``.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

import tdlkit
from tdlkit import automata as A
from tdlkit.run import run

ROOT = Path(__file__).resolve().parent.parent.parent


def description() -> str:
    """One line for ``--help``."""
    return "Run the paper's room-to-room delivery on the Robuter in aalborg-d1."


def argument_parser() -> argparse.ArgumentParser:
    """The demo's options."""
    parser = argparse.ArgumentParser(prog="tdlkit-demo", description=description())
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="out/demo")
    parser.add_argument("--max-time", type=float, default=600.0)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the demo and prints its report."""
    args = argument_parser().parse_args(argv)
    t0 = time.perf_counter()
    program = tdlkit.load(ROOT / "examples" / "paper.tdl")
    task = program.task("MultiRoom")
    sup = task.compile(copies=3)
    a = sup.automaton
    print(
        "task:   MultiRoom := Init ; Bumper # (Plan<goal_i, door_i> :: "
        "((GoTo(goal_i) ; Servo(door_i)) # Detect))"
    )
    print(
        f"supervisor: {a.num_states} states, {a.num_transitions} transitions, "
        f"{len(a.event_names)} events ({len(a.controllable_events)} controllable), "
        f"nonblocking={A.is_nonblocking(a)}"
    )
    small = task.compile(copies=3, minimize=True).automaton
    print(f"minimal supervisor: {small.num_states} states")
    result = run(
        program,
        "MultiRoom",
        world="aalborg-d1",
        platform="robuter",
        seed=args.seed,
        max_time=args.max_time,
    )
    out = result.write(args.out)
    s = result.summary
    print(
        f"run:    {s['status']} after {s['sim_time']:.1f} s simulated, goal "
        f"{'reached' if s['goal_reached'] else 'not reached'}, path {s['path_length']:.1f} m, "
        f"{s['collisions']} collision(s), odometry error {s['final_odometry_error']:.2f} m"
    )
    doors = [e for e in result.trace if e["event"].endswith("door_completed")]
    legs = [e for e in result.trace if e["event"].endswith("path_available")]
    print(
        f"        {len(legs)} leg(s) planned, {len(doors)} door(s) passed, {s['events']} events "
        f"({s['unexpected']} unexpected)"
    )
    unexpected = Counter(e["event"] for e in result.trace if e["kind"] == "unexpected")
    if unexpected:
        # In the paper's expression Detect's `obst` is shared with GoTo, and once GoTo has
        # ended the left operand of `#` cannot take it: the composition ignores it (SPEC §4).
        top, n = unexpected.most_common(1)[0]
        print(
            f"        unexpected: {n} × {top} (not accepted by the composition in that state; "
            "`tdl verify examples/paper.tdl --task MultiRoom` explains)"
        )
    if s.get("failure_event"):
        # In a successful delivery the last failure is Plan's "no more legs", which ends
        # the `::` recursion; it is the task's failure only when the task failed.
        what = "failure from" if s["status"] != "success" else "recursion ended by"
        print(f"        {what} {s['failure_event']}")
    print(f"files:  {out}/summary.json trace.jsonl run.mcap figure.png figure.pdf")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
