"""Regenerates the results of docs/experiments.md (issue 14): the `paper` and `improved`
campaigns on the paper's three series with the `hw1996` profile, the ablation of each
repair, the sensitivity of the paper rate to each uncertain profile parameter, the
failure-cause table with example runs, and the paper's Figures 9, 10 and 13 from named
runs.

    python experiments/reproduce.py all --out out/hw1996          # everything (~10 min)
    python experiments/reproduce.py replay paper 417 --out out/x  # one run, kept, with figure

Every campaign is ``run_campaign`` with a fixed seed, so the tables are the same on any
machine; ``replay PRESET INDEX`` reruns run INDEX of that preset's campaign (same seed,
same draws) with its trace, run.mcap and figure. ``--write`` puts the tables into the
marked sections of docs/experiments.md.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from _sections import write_sections  # noqa: E402
from tdlkit import data  # noqa: E402
from tdlkit import experiment as X  # noqa: E402

SERIES = ("series1", "series2", "series3")
SEED = 2026
RUNS = 200
SENSITIVITY_RUNS = 100
ABLATIONS = {
    "improved-no-recovery": "recovery (Retreat and retry after a collision)",
    "improved-no-localize": "localize (before each retry / at each leg's end)",
    "improved-no-map-check": "map-checked door hypotheses (`Servo.map_check`)",
    "improved-no-fusion": "sonar/stereo fusion in Detect (`source`, `confirm`)",
    "improved-no-goal-check": "drift-aware goal check (`GoTo.goal_fresh`)",
}
PROFILE = X.PROFILES_DIR / "hw1996.toml"


#: Ablations of two repairs at once, built from a shipped preset by dropping run
#: parameters: name → (what is removed, base preset, parameters dropped). The Robuter's
#: free-goal failures have two repairs that each cover the other (`localize` puts the
#: odometry right before each attempt, `goal-check` ignores the cells that drifted), so
#: each single ablation shows little; this one shows what the pair buys.
JOINT_ABLATIONS = {
    "improved-no-localize-no-goal-check": (
        "localize and goal check together",
        "improved-no-localize",
        ("GoTo.goal_fresh",),
    ),
}


def series_for(preset: str) -> list[X.Series]:
    """The paper's three series, each with ``preset`` applied (a joint ablation: its base
    preset with the run parameters it drops removed)."""
    if preset not in JOINT_ABLATIONS:
        return [X.load_series(s) for s in SERIES]
    _, base, drop = JOINT_ABLATIONS[preset]
    out = []
    for name in SERIES:
        s = X.load_series(name).preset(base)
        out.append(replace(s, params=tuple(kv for kv in s.params if kv[0] not in drop), presets={}))
    return out


def campaign(preset: str, out: Path, runs: int, profile: str | None = None) -> list[dict[str, Any]]:
    """One campaign of the paper's three series; a campaign already finished in ``out``
    (same seed, runs, preset and series files) is read back, not run again."""
    X.run_campaign(
        series_for(preset),
        runs=runs,
        seed=SEED,
        out=out,
        preset=preset,
        plots=False,
        profile=profile,
        resume=True,
    )
    return X._read_rows(out / "results.csv")


def free_failures(rows: list[dict[str, Any]], cause: str | None = None) -> int:
    """Failed runs that could succeed (the goal free), of ``cause`` or of any."""
    return sum(
        1
        for r in rows
        if r["status"] != "success"
        and not r["goal_occupied"]
        and (cause is None or r["failure_cause"] == cause)
    )


def free_goal_failures(rows: list[dict[str, Any]]) -> int:
    """Series 2 Robuter runs with a free goal that ended in `goal-in-obstacle` (obstacle
    cells on the goal in the odometry frame, which the drift moves)."""
    robuter2 = [r for r in rows if r["series"] == "series2" and r["platform"] == "robuter"]
    return free_failures(robuter2, "goal-in-obstacle")


def rate(rows: list[dict[str, Any]], feasible: bool = False) -> tuple[int, int]:
    rs = [r for r in rows if not (feasible and r["goal_occupied"])]
    return sum(1 for r in rs if r["status"] == "success"), len(rs)


def only(rows: list[dict[str, Any]], series: str) -> list[dict[str, Any]]:
    return [r for r in rows if r["series"] == series]


def pct(k: int, n: int) -> str:
    lo, hi = X.wilson(k, n)
    return f"{100 * k / n:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]" if n else "—"


def newcombe(k1: int, n1: int, k2: int, n2: int) -> tuple[float, float, float]:
    """Difference p1 − p2 with Newcombe's hybrid score interval (from Wilson intervals)."""
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = X.wilson(k1, n1)
    l2, u2 = X.wilson(k2, n2)
    d = p1 - p2
    return d, d - math.hypot(p1 - l1, u2 - p2), d + math.hypot(u1 - p1, p2 - l2)


def group_table(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| series | platform | runs | success | 95 % CI | feasible (goal free) | failure causes |",
        "|---|---|---:|---:|---|---|---|",
    ]
    for g in X.summarise(rows):
        lo, hi = g["ci95"]
        feas = (
            f"{100 * g['feasible_success_rate']:.0f} % of {g['feasible_runs']}"
            if g["goal_occupied_runs"]
            else "—"
        )
        causes = ", ".join(f"{c} {n}" for c, n in g["failure_causes"].items()) or "—"
        lines.append(
            f"| {g['series']} | {g['platform']} | {g['runs']} | {100 * g['success_rate']:.1f} % "
            f"| [{100 * lo:.1f}, {100 * hi:.1f}] | {feas} | {causes} |"
        )
    return "\n".join(lines)


def pooled_row(name: str, rows: list[dict[str, Any]]) -> str:
    cells = []
    for plat in ("labmate", "robuter"):
        cells.append(pct(*rate([r for r in rows if r["platform"] == plat])))
    cells.append(pct(*rate(rows)))
    k, n = rate(rows, feasible=True)
    cells.append(f"{pct(k, n)} of {n}")
    return f"| {name} | " + " | ".join(cells) + " |"


#: The series the paper itself reports per platform (section 4.3): "The TRC Labmate was
#: used for the experiment series 1 and 2"; the Robuter's "similar experiments" were
#: "already presented, see [13]", and "the third series of experiments were carried out
#: with this platform". A second reading of what "45-50 % with both systems" pools, shown
#: beside the first (every group), never instead of it.
REPORTED = {("series1", "labmate"), ("series2", "labmate"), ("series3", "robuter")}


def reported(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if (r["series"], r["platform"]) in REPORTED]


def leading(rows: list[dict[str, Any]]) -> tuple[int, int]:
    """Mistaken doorways and collisions among the runs that could succeed."""
    return free_failures(rows, "mistaken-doorway"), free_failures(rows, "collision")


def split(rows: list[dict[str, Any]]) -> tuple[float, float, float] | None:
    """The paper does not say how its runs split over the platforms. Over the groups it
    reports (Labmate series 1-2 pooled as run, the Robuter's series 3), the share ``w`` of
    Robuter series-3 runs from which on mistaken doorways outnumber collisions, and the
    pooled success at ``w`` and at ``w = 1`` (point estimates; the pool is linear in
    ``w``). None when no share makes mistaken doorways lead."""
    lab = [r for r in reported(rows) if r["platform"] == "labmate"]
    s3 = only(rows, "series3")
    if not lab or not s3:
        return None
    (ml, cl), (ms, cs) = leading(lab), leading(s3)
    gl, gs = (cl - ml) / len(lab), (ms - cs) / len(s3)
    if gs <= 0:
        return None
    w = max(gl, 0.0) / (max(gl, 0.0) + gs)
    pl, ps = rate(lab)[0] / len(lab), rate(s3)[0] / len(s3)
    return w, 100 * ((1 - w) * pl + w * ps), 100 * ps


def split_interval(
    rows: list[dict[str, Any]], draws: int = 2000, seed: int = SEED
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """95 % percentile-bootstrap intervals of ``split``'s share and of the pool at it: the
    Labmate's and series 3's runs resampled with replacement, each group apart (seeded;
    a draw in which no share makes mistaken doorways lead counts as a share of 1)."""
    lab = [r for r in reported(rows) if r["platform"] == "labmate"]
    s3 = only(rows, "series3")
    if split(rows) is None:
        return None
    rng = np.random.default_rng(seed)
    ws, pools = [], []
    for _ in range(draws):
        sample = [lab[i] for i in rng.integers(0, len(lab), len(lab))]
        sample += [s3[i] for i in rng.integers(0, len(s3), len(s3))]
        sp = split(sample)
        ws.append(1.0 if sp is None else sp[0])
        pools.append(rate(only(sample, "series3"))[0] / len(s3) * 100 if sp is None else sp[1])
    w_lo, w_hi = np.percentile(ws, [2.5, 97.5])
    p_lo, p_hi = np.percentile(pools, [2.5, 97.5])
    return (float(w_lo), float(w_hi)), (float(p_lo), float(p_hi))


#: The paper's rate: "An average of 45-50% success was obtained with both systems" (section
#: 4.3), each system's own average.
PAPER_RATE = (0.45, 0.50)


def overlaps(k: int, n: int) -> bool:
    """Whether the 95 % Wilson interval of ``k`` successes in ``n`` runs overlaps the
    paper's 45-50 %."""
    lo, hi = X.wilson(k, n)
    return lo <= PAPER_RATE[1] and hi >= PAPER_RATE[0]


def overlapping(n: int) -> tuple[int, int]:
    """The fewest and the most successes of ``n`` runs for which ``overlaps`` holds."""
    ks = [k for k in range(n + 1) if overlaps(k, n)]
    return ks[0], ks[-1]


def bound_section(rows: list[dict[str, Any]]) -> str:
    """Whether mistaken doorways can lead the causes over the groups the paper reports, at
    the campaign's split, while each platform's rate overlaps 45-50 %. The Labmate has no
    Servo ("Presently the Servo(door) behavior has only been implemented on the Robuter",
    section 4.2), so none of its failures is a mistaken doorway, and at most every failure
    of the Robuter's series 3 is one: the most failures series 3 can have under the overlap
    bounds the mistaken doorways, the fewest the Labmate can have bounds what its causes
    share out. Derived from the Wilson interval and the runs as drawn, not from a model."""
    rep = reported(rows)
    lab = [r for r in rep if r["platform"] == "labmate"]
    s3 = only(rep, "series3")
    occupied = sum(1 for r in lab if r["goal_occupied"])
    _, lab_most = overlapping(len(lab))
    s3_fewest, _ = overlapping(len(s3))
    free = {
        c: free_failures(lab, c) for c in {r["failure_cause"] for r in lab if r["failure_cause"]}
    }
    top = max(free, key=lambda c: (free[c], c))
    k_lab, k_s3 = rate(lab)[0], rate(s3)[0]
    return "\n".join(
        [
            "| group | runs | successes under the 45-50 % overlap | failures that could "
            "succeed, under the overlap | as run |",
            "|---|---:|---|---|---|",
            f"| Labmate series 1-2 | {len(lab)} | at most {lab_most} "
            f"({100 * lab_most / len(lab):.1f} %) | at least {len(lab) - lab_most - occupied} "
            f"({occupied} goals occupied by design), none a mistaken doorway | {k_lab} "
            f"successes; {free_failures(lab)} free failures, {free[top]} of them `{top}` |",
            f"| Robuter series 3 | {len(s3)} | at least {s3_fewest} "
            f"({100 * s3_fewest / len(s3):.1f} %) | at most {len(s3) - s3_fewest}, every one "
            f"possibly a mistaken doorway | {k_s3} successes; "
            f"{free_failures(s3, 'mistaken-doorway')} mistaken doorways |",
        ]
    )


def causes(rows: list[dict[str, Any]]) -> list[tuple[str, dict[str, int], int, dict[str, Any]]]:
    """Failure causes of the runs that could succeed, most frequent first, with the count
    per series and the first run of each as its example; occupied goals apart."""
    table: dict[str, tuple[dict[str, int], list[dict[str, Any]]]] = {}
    for r in rows:
        if r["status"] == "success":
            continue
        c = "goal occupied (by design)" if r["goal_occupied"] else r["failure_cause"]
        per, ex = table.setdefault(c, ({}, []))
        per[r["series"]] = per.get(r["series"], 0) + 1
        ex.append(r)
    out = [
        (c, per, sum(per.values()), min(ex, key=lambda r: int(r["run"])))
        for c, (per, ex) in table.items()
    ]
    return sorted(out, key=lambda t: (t[0].startswith("goal occupied"), -t[2]))


def replay(preset: str, index: int, out: Path, profile: str | None = None) -> Path:
    """Reruns run ``index`` of ``preset``'s campaign with its trace, run.mcap and figure."""
    spec = X.specs(series_for(preset), RUNS, SEED, preset, None, None, profile)[index]
    X.run_one(replace(spec, keep=str(out), figure=True))
    return out / f"{index:05d}"


def write_profile(out: Path, name: str, edit: dict[str, str]) -> Path:
    """A copy of hw1996 with some ``key = value`` lines replaced (by table)."""
    text = PROFILE.read_text(encoding="utf-8")
    table = ""
    lines = []
    for line in text.splitlines():
        m = re.match(r"\[(.+)\]", line.strip())
        if m:
            table = m.group(1)
        key = (
            line.split("=")[0].strip() if "=" in line and not line.lstrip().startswith("#") else ""
        )
        lines.append(f"{key} = {edit[f'{table}.{key}']}" if f"{table}.{key}" in edit else line)
    out.mkdir(parents=True, exist_ok=True)
    p = out / f"{name}.toml"
    p.write_text("\n".join(lines).replace('name = "hw1996"', f'name = "{name}"') + "\n")
    return p


def exact_odometry_profile(out: Path) -> Path:
    """hw1996 with odometry without error terms: no wheel-diameter or wheelbase error and
    no slip (every other value as shipped; what is left is the odometry's integration,
    well under a millimetre over metres, tests/test_uncertainty.py)."""
    text = PROFILE.read_text(encoding="utf-8")
    keys = "left_scale_error|right_scale_error|wheel_base_error"
    text = re.sub(rf"(?m)^({keys}) = .*$", r"\1 = 0.0", text)
    text = re.sub(r"(?m)^wheel_base_error = 0\.0$", "wheel_base_error = 0.0\nslip = 0.0", text)
    out.mkdir(parents=True, exist_ok=True)
    p = out / "exact-odometry.toml"
    p.write_text(text.replace('name = "hw1996"', 'name = "exact-odometry"'), encoding="utf-8")
    return p


def drift_section(out: Path, base: list[dict[str, Any]]) -> str:
    """The paper campaign again with exact odometry: per group, success and the failures
    of the runs that could succeed, so the difference is what the odometry's drift did
    (net: a changed path also changes what the other sensors meet)."""
    prof = exact_odometry_profile(out / "profiles")
    rows = campaign("paper", out / "exact-odometry", RUNS, str(prof))

    def row(label: str, a: list[dict[str, Any]], b: list[dict[str, Any]]) -> str:
        ca, cb = free_failures(a, "collision"), free_failures(b, "collision")
        return (
            f"| {label} | {pct(*rate(a))} | {pct(*rate(b))} | {ca} → {cb} "
            f"| {free_failures(a) - ca} → {free_failures(b) - cb} |"
        )

    lines = [
        "| series | platform | success, hw1996 odometry | success, exact odometry "
        "| collisions (goal free), hw1996 → exact | other failures (goal free), hw1996 → exact |",
        "|---|---|---|---|---:|---:|",
    ]
    for series in SERIES:
        for plat in ("labmate", "robuter"):
            a = [r for r in base if r["series"] == series and r["platform"] == plat]
            b = [r for r in rows if r["series"] == series and r["platform"] == plat]
            if a:
                lines.append(row(f"{series} | {plat}", a, b))
    lines.append(row("all | both", base, rows))
    return "\n".join(lines)


SENSITIVITY: list[tuple[str, str, dict[str, str]]] = [
    (
        "specular angle 12°",
        "critical_angle_deg 12 (sourced 12-15°)",
        {"sonar.critical_angle_deg": "12"},
    ),
    ("specular angle 15°", "critical_angle_deg 15", {"sonar.critical_angle_deg": "15"}),
    ("diffuse share 0.3", "roughness 0.1 → 0.3 (rougher surfaces)", {"sonar.roughness": "0.3"}),
    (
        "ring twice as fast",
        "two opposite transducers at once: 0.17 s / 0.35 s",
        {"sonar.firing.per_group": "2"},
    ),
    ("ring slot for 10.7 m", "62 ms slot: 0.74 s / 1.49 s", {"sonar.firing.slot": "0.062"}),
    (
        "odometry errors ×0.5",
        "Ed, Eb halved",
        {
            f"odometry.{p}.{k}": v
            for p in ("labmate", "robuter")
            for k, v in (
                ("left_scale_error", "0.001"),
                ("right_scale_error", "-0.001"),
                ("wheel_base_error", "0.0025"),
            )
        },
    ),
    (
        "odometry errors ×2",
        "Ed, Eb doubled",
        {
            f"odometry.{p}.{k}": v
            for p in ("labmate", "robuter")
            for k, v in (
                ("left_scale_error", "0.004"),
                ("right_scale_error", "-0.004"),
                ("wheel_base_error", "0.01"),
            )
        },
    ),
    (
        "Labmate's wheel-diameter sign mirrored",
        "the Labmate's left/right scale errors +0.002/−0.002 → −0.002/+0.002 (no source "
        "for the sign)",
        {
            "odometry.labmate.left_scale_error": "-0.002",
            "odometry.labmate.right_scale_error": "0.002",
        },
    ),
    ("no stereo false matches", "false_patch 0.05 → 0", {"stereo.false_patch": "0"}),
    (
        "stereo at 1 Hz",
        "period and latency 0.33 → 1 s (sourced: at most 3 Hz)",
        {"stereo.period": "1.0", "stereo.latency": "1.0"},
    ),
    ("stereo without latency", "latency 0.33 → 0 s", {"stereo.latency": "0"}),
    (
        "late stereo cells not compensated",
        "compensate true → false: placed at the pose of delivery",
        {"stereo.compensate": "false"},
    ),
    (
        "stereo every tick",
        "period and latency 0.33 → 0: a frame every 0.1 s tick, at once (this page's "
        "earlier versions)",
        {"stereo.period": "0", "stereo.latency": "0"},
    ),
    (
        "stereo sees table tops",
        "ground_plane false (an ideal detector)",
        {"stereo.ground_plane": "false"},
    ),
    (
        "appearance noise 0.3",
        "appearance_noise 0.15 → 0.3",
        {"door_detector.appearance_noise": "0.3"},
    ),
]


def series_variant(out: Path, series: str, name: str, edits: dict[str, str]) -> Path:
    """A copy of a shipped series file with some ``[draw]`` lines replaced (by key; the
    series' own ``[draw]``, which comes before any ``[platform.NAME.draw]``)."""
    src = (data.series_dir() / f"{series}.toml").read_text(encoding="utf-8")
    src = src.replace('"campaigns.tdl"', f'"{data.series_dir() / "campaigns.tdl"}"')
    own, sep, rest = src.partition("\n[platform.")
    for key, value in edits.items():
        own, n = re.subn(rf"(?m)^{key} = .*$", f"{key} = {value}", own)
        assert n == 1, (series, key)
    src = own + sep + rest
    out.mkdir(parents=True, exist_ok=True)
    p = out / f"{series}-{name}.toml"
    p.write_text(src, encoding="utf-8")
    return p


#: Variants of one series' draws (not of the profile): name, change, series, edits. Only
#: that series' runs change, and run i depends only on (seed, i), so the pooled rate is the
#: base campaign's other series plus the variant's runs.
SERIES_VARIANTS: list[tuple[str, str, str, dict[str, str]]] = [
    (
        "door false positives 0.05",
        "drawn per run in [0.05, 0.4] → 0.05 (series 3 only: series 1-2 have no door)",
        "series3",
        {
            "noise": "{ sonar_noise = [0.8, 1.5], odometry_slip = [0.8, 1.5], "
            "door_false_positive = [0.05, 0.05] }"
        },
    ),
    (
        "door false positives 0.4",
        "drawn per run in [0.05, 0.4] → 0.4",
        "series3",
        {
            "noise": "{ sonar_noise = [0.8, 1.5], odometry_slip = [0.8, 1.5], "
            "door_false_positive = [0.4, 0.4] }"
        },
    ),
    (
        "series 1 as 2-4 m hops",
        "the Labmate's series 1 drawn in the open southern half of the lab (the first pass's "
        "choice, no source; the Robuter's, in D1-105, unchanged)",
        "series1",
        {
            "start": "{ x = [-3.5, -1.5], y = [-6.2, -5.0], theta = [0.8, 2.3] }",
            "goal": "{ x = [-3.5, -1.0], y = [-3.5, -2.0] }",
        },
    ),
]


def headline_sections(rows: dict[str, list[dict[str, Any]]]) -> dict[str, str]:
    """The group tables of both presets, the pooled rates on both readings, the split
    from which mistaken doorways lead, and the bound on it at the campaign's split."""
    sections = {"paper": group_table(rows["paper"]), "improved": group_table(rows["improved"])}
    sections["pooled"] = "\n".join(
        [
            "| preset | labmate | robuter | both | both, feasible runs only |",
            "|---|---|---|---|---|",
            pooled_row("paper", rows["paper"]),
            pooled_row("improved", rows["improved"]),
            pooled_row("paper, as reported (Labmate 1-2, Robuter 3)", reported(rows["paper"])),
            pooled_row(
                "improved, as reported (Labmate 1-2, Robuter 3)", reported(rows["improved"])
            ),
        ]
    )
    sp, ci = split(reported(rows["paper"])), split_interval(reported(rows["paper"]))
    md, col = leading(reported(rows["paper"]))
    sections["split"] = "\n".join(
        [
            "| preset | mistaken doorways : collisions as run | break-even share of Robuter "
            "series-3 runs [95 % bootstrap] | pooled at that share [95 % bootstrap] "
            "| Robuter series 3 alone |",
            "|---|---:|---:|---:|---:|",
            f"| paper, as reported | {md} : {col} | "
            + (
                f"{100 * sp[0]:.0f} % [{100 * ci[0][0]:.0f}, {100 * ci[0][1]:.0f}] "
                f"| {sp[1]:.1f} % [{ci[1][0]:.1f}, {ci[1][1]:.1f}] | {sp[2]:.1f} % |"
                if sp and ci
                else "none | — | — |"
            ),
        ]
    )
    sections["bound"] = bound_section(rows["paper"])
    return sections


def cause_section(out: Path, rows: list[dict[str, Any]]) -> tuple[str, dict[str, int]]:
    """The paper preset's causes, each with its first run replayed into docs/img."""
    img = ROOT / "docs" / "img"
    lines = [
        "| cause | series1 | series2 | series3 | runs | example run (replay) |",
        "|---|---:|---:|---:|---:|---|",
    ]
    examples = {}
    for c, per, n, ex in causes(rows):
        slug = re.sub(r"[^a-z]+", "-", c.lower()).strip("-")
        d = replay("paper", int(ex["run"]), out / "examples")
        fig = img / f"hw1996-cause-{slug}.png"
        shutil.copy(d / "figure.png", fig)
        examples[c] = int(ex["run"])
        lines.append(
            f"| {c} | {per.get('series1', 0)} | {per.get('series2', 0)} | {per.get('series3', 0)} "
            f"| {n} | run {ex['run']} ({ex['series']}, {ex['platform']}): "
            f"`python experiments/reproduce.py replay paper {ex['run']}`, "
            f"[figure](img/{fig.name}) |"
        )
    return "\n".join(lines), examples


def figures_section(out: Path, rows: list[dict[str, Any]]) -> str:
    """The paper's Figures 9, 10 and 13 from named runs of the paper campaign."""
    img = ROOT / "docs" / "img"
    picks = {
        "figure9": ("series2", "labmate", lambda r: r["status"] == "success"),
        "figure10": (
            "series2",
            "labmate",
            lambda r: r["failure_cause"] == "collision" and not r["goal_occupied"],
        ),
        "figure13": ("series3", "robuter", lambda r: r["status"] == "success"),
    }
    figs = []
    for name, (series, plat, ok) in picks.items():
        cand = [r for r in rows if r["series"] == series and r["platform"] == plat and ok(r)]
        if not cand:
            continue
        run = min(cand, key=lambda r: int(r["run"]))
        d = replay("paper", int(run["run"]), out / "figures")
        shutil.copy(d / "figure.png", img / f"hw1996-{name}.png")
        how = run["status"] + (f", {run['failure_cause']}" if run["failure_cause"] else "")
        world = Path(X.load_series(series).on(plat).world).stem
        figs.append(
            f"| {name.replace('figure', 'Figure ')} | run {run['run']}: {series}, world {world}, "
            f"{plat}, seed {run['seed']}, preset paper; {how}. Replay: `python "
            f"experiments/reproduce.py replay paper {run['run']}` "
            f"| ![{name}](img/hw1996-{name}.png) |"
        )
    return "\n".join(["| paper | named run | figure |", "|---|---|---|", *figs])


def ablation_section(rows: dict[str, list[dict[str, Any]]]) -> str:
    """Each repair removed in turn: its cost against `improved` over the feasible runs."""
    ki, ni = rate(rows["improved"], feasible=True)
    lines = [
        "| preset | repair removed | success, feasible runs | cost in points [95 % CI] "
        "| Robuter free-goal `goal-in-obstacle` (series 2) |",
        "|---|---|---|---|---:|",
        f"| paper | all five | {pct(*rate(rows['paper'], feasible=True))} | — "
        f"| {free_goal_failures(rows['paper'])} |",
        f"| improved | — | {pct(ki, ni)} | — | {free_goal_failures(rows['improved'])} |",
    ]
    what_of = {**ABLATIONS, **{p: w for p, (w, _, _) in JOINT_ABLATIONS.items()}}
    for p, what in what_of.items():
        k, n = rate(rows[p], feasible=True)
        d, lo, hi = newcombe(ki, ni, k, n)
        lines.append(
            f"| {p} | {what} | {pct(k, n)} | {100 * d:+.1f} [{100 * lo:+.1f}, {100 * hi:+.1f}] "
            f"| {free_goal_failures(rows[p])} |"
        )
    return "\n".join(lines)


def sensitivity_section(out: Path) -> str:
    """The pooled paper rate with each profile parameter (SENSITIVITY) and series draw
    (SERIES_VARIANTS) changed in turn, against hw1996 as shipped, at SENSITIVITY_RUNS."""
    base = campaign("paper", out / "sens-base", SENSITIVITY_RUNS)
    kb, nb = rate(base)
    lines = [
        "| variant | change | pooled paper success | Δ points [95 % CI] | series1 | series2 "
        "| series3 |",
        "|---|---|---|---|---|---|---|",
        f"| hw1996 as shipped | — | {pct(kb, nb)} | — | "
        + " | ".join(pct(*rate(only(base, x))) for x in SERIES)
        + " |",
    ]

    def row(name: str, change: str, k: int, n: int, per: str) -> str:
        d, lo, hi = newcombe(k, n, kb, nb)
        return (
            f"| {name} | {change} | {pct(k, n)} "
            f"| {100 * d:+.1f} [{100 * lo:+.1f}, {100 * hi:+.1f}] | {per} |"
        )

    for name, change, edit in SENSITIVITY:
        slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
        prof = write_profile(out / "profiles", slug, edit)
        rs = campaign("paper", out / f"sens-{slug}", SENSITIVITY_RUNS, str(prof))
        per = " | ".join(pct(*rate(only(rs, x))) for x in SERIES)
        lines.append(row(name, change, *rate(rs), per))
    for name, change, series, edits in SERIES_VARIANTS:
        slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
        v = X.load_series(series_variant(out / "series", series, slug, edits))
        # The variant's runs are indexed as in the whole campaign (series before it first).
        before = [X.load_series(x) for x in SERIES[: SERIES.index(series)]]
        X.run_campaign(
            [*before, v],
            runs=SENSITIVITY_RUNS,
            seed=SEED,
            out=out / f"sens-{slug}",
            preset="paper",
            plots=False,
        )
        rv = only(X._read_rows(out / f"sens-{slug}" / "results.csv"), series)
        pooled = [r for r in base if r["series"] != series] + rv
        per = " | ".join(pct(*rate(rv if x == series else only(base, x))) for x in SERIES)
        lines.append(row(name, change, *rate(pooled), per))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    global RUNS, SENSITIVITY_RUNS
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["all", "replay"])
    ap.add_argument("args", nargs="*")
    ap.add_argument("--out", default="out/hw1996")
    ap.add_argument("--write", metavar="DOC")
    ap.add_argument("--runs", type=int, default=RUNS, help="per series and platform")
    ap.add_argument("--sensitivity-runs", type=int, default=SENSITIVITY_RUNS)
    a = ap.parse_args(argv)
    RUNS, SENSITIVITY_RUNS = a.runs, a.sensitivity_runs
    out = Path(a.out)
    if a.what == "replay":
        d = replay(a.args[0], int(a.args[1]), out)
        print(f"wrote {d}")
        return 0
    rows = {
        p: campaign(p, out / p, RUNS) for p in ("paper", "improved", *ABLATIONS, *JOINT_ABLATIONS)
    }
    sections = headline_sections(rows)
    sections["drift"] = drift_section(out, rows["paper"])
    img = ROOT / "docs" / "img"
    # The campaigns' success-rate and failure-cause figures, drawn from these rows.
    for p in ("paper", "improved"):
        X.figures(series_for(p), X.summarise(rows[p]), rows[p], out / p)
        shutil.copy(out / p / "success_rates.png", img / f"experiments-{p}-success.png")
    shutil.copy(out / "paper" / "failure_causes.png", img / "experiments-paper-causes.png")
    sections["causes"], examples = cause_section(out, rows["paper"])
    sections["figures"] = figures_section(out, rows["paper"])
    sections["ablation"] = ablation_section(rows)
    sections["sensitivity"] = sensitivity_section(out)
    res = {"sections": sections, "examples": examples}
    (out / "report.json").write_text(json.dumps(res, indent=2), encoding="utf-8")
    for name, text in sections.items():
        print(f"\n## {name}\n{text}")
    if a.write:
        write_sections(a.write, "hw1996", sections)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
