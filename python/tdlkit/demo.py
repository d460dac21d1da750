"""The main job (``make demo``): a supervisory-control walk-through on the engine.

A transfer line of machines and buffers (the classic Ramadge–Wonham example) is composed,
checked, and restricted by the supremal controllable nonblocking supervisor, with the
numbers printed as they come.
"""

from __future__ import annotations

import argparse
import time

from tdlkit import Automaton
from tdlkit import automata as A


def description() -> str:
    """One line for ``--help``."""
    return "Compose a transfer line, synthesise its supervisor, and report."


def machine(i: int) -> Automaton:
    """Machine ``M_i``: Idle -s-> Working -f-> Idle, Working -b-> Down -r-> Idle."""
    return Automaton.from_dict(
        {
            "states": 3,
            "initial": 0,
            "events": [
                {"name": f"s{i}", "controllable": True},
                {"name": f"f{i}"},
                {"name": f"b{i}"},
                {"name": f"r{i}", "controllable": True},
            ],
            "transitions": [[0, 0, 1], [1, 1, 0], [1, 2, 2], [2, 3, 0]],
            "marked": [0],
        }
    )


def buffer(i: int, capacity: int) -> Automaton:
    """Buffer ``B_i`` between ``M_i`` and ``M_{i+1}``: ``f_i`` fills, ``s_{i+1}`` empties."""
    transitions = [[k, 0, k + 1] for k in range(capacity)]
    transitions += [[k + 1, 1, k] for k in range(capacity)]
    return Automaton.from_dict(
        {
            "states": capacity + 1,
            "initial": 0,
            "events": [{"name": f"f{i}"}, {"name": f"s{i + 1}", "controllable": True}],
            "transitions": transitions,
            "marked": [0],
        }
    )


def argument_parser() -> argparse.ArgumentParser:
    """The demo's options."""
    parser = argparse.ArgumentParser(prog="tdlkit-demo", description=description())
    parser.add_argument("--machines", type=int, default=6)
    parser.add_argument("--capacity", type=int, default=2)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the demo and prints its report."""
    args = argument_parser().parse_args(argv)
    n, k = args.machines, args.capacity
    t0 = time.perf_counter()
    plant = A.product(*[machine(i) for i in range(1, n + 1)])
    spec = A.product(*[buffer(i, k) for i in range(1, n)])
    print(f"plant: {n} machines -> {plant.num_states} states, {plant.num_transitions} transitions")
    print(f"spec:  {n - 1} buffers of capacity {k} -> {spec.num_states} states")
    closed = A.product(plant, spec)
    witness = A.controllability_violation(plant, closed)
    if witness is not None:
        trace, event = witness
        shown = " ".join(trace) if trace else "(start)"
        print(f"the buffers alone are not controllable: after {shown}, '{event}' would overflow")
    sup = A.supcon(plant, spec)
    print(
        f"supervisor: {sup.num_states} states, {sup.num_transitions} transitions, "
        f"controllable={A.is_controllable(plant, sup)}, nonblocking={A.is_nonblocking(sup)}"
    )
    small = A.minimize(sup)
    print(f"minimal supervisor: {small.num_states} states")
    print(f"done in {time.perf_counter() - t0:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
