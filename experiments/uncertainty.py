"""The `paper` preset's rate under all unsourced parameters at once (issue 14).

Results: docs/experiments.md, "The unsourced parameters together".

The sensitivity table of ``reproduce.py`` moves one uncertain parameter at a time to an
end of its range. This study moves them all together: ``K`` parameter sets drawn by Latin
hypercube sampling over the ranges below (each range's reason beside it), and for each set
the `paper` campaign of the paper's three series with ``N`` runs per series and platform,
the same seed, so every set meets the same starts, goals, boxes and noise draws (common
random numbers) and differs only in the hardware it runs on. It answers three questions the
one-at-a-time table cannot:

* over the joint ranges, which pooled success rates can the paper's mechanisms give, and
  do the paper's 45–50 % lie among them (per set: the rate with its Wilson interval, on
  both readings of what the paper pools);
* in which sets does `mistaken-doorway` outweigh collisions, as the paper's "primary
  cause" says it should;
* which parameter carries the rate: an ordinary least-squares fit of the set's pooled rate
  on the parameters, each scaled to its range, so a coefficient is the change in points
  from the range's one end to the other, with its 95 % interval.

Nothing here changes the shipped profile: the study reports what the ranges allow and
picks no set.

    python experiments/uncertainty.py --out out/uncertainty --write docs/experiments.md
    python experiments/uncertainty.py --sets 16 --runs 10 --out /tmp/u  # a quick look

Rerunning into the same ``--out`` reads finished sets back (a set's directory keeps the
parameters it ran with and refuses others).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import reproduce as R

from _sections import write_sections
from tdlkit import experiment as X

SETS = 64
RUNS = 100


@dataclass(frozen=True)
class Unknown:
    """One parameter the paper and the hardware's documents leave open, and its range.

    ``kind`` is ``linear`` (uniform in [low, high]), ``log`` (log-uniform) or ``sign``
    (−1 or +1, each with probability ½; low and high unused)."""

    name: str
    what: str
    low: float
    high: float
    kind: str
    why: str


#: The study's parameters. Every other profile value keeps its source (hw1996.toml).
UNKNOWNS: tuple[Unknown, ...] = (
    Unknown(
        "odometry",
        "systematic odometry error, × hw1996's Ed, Eb",
        0.5,
        2.0,
        "log",
        "UMBmark's order for an uncalibrated base; the sensitivity table's ×0.5 and ×2",
    ),
    Unknown(
        "labmate_ed_sign",
        "sign of the Labmate's wheel-diameter error",
        0,
        0,
        "sign",
        "no source; which wheel reads long is a property of one robot",
    ),
    Unknown("labmate_eb_sign", "sign of the Labmate's wheelbase error", 0, 0, "sign", "no source"),
    Unknown(
        "robuter_ed_sign",
        "sign of the Robuter's wheel-diameter error",
        0,
        0,
        "sign",
        "no source; series 3 depends on it (series3_drift.py)",
    ),
    Unknown("robuter_eb_sign", "sign of the Robuter's wheelbase error", 0, 0, "sign", "no source"),
    Unknown(
        "false_patch",
        "stereo false-match patch per frame",
        0.0,
        0.10,
        "linear",
        "'a few per cent' of frames after a consistency check (Scharstein & Szeliski's "
        "5 % bad pixels is a per-pixel figure); 0 to twice the shipped 5 %",
    ),
    Unknown(
        "stereo_period",
        "stereo frame period (s)",
        0.33,
        1.0,
        "log",
        "at most the 3 Hz of 1998's correlation stereo (Little, Jennings & Murray), down to 1 Hz",
    ),
    Unknown(
        "latency_share",
        "stereo latency, share of the period",
        0.0,
        1.0,
        "linear",
        "1: a processor-bound workstation delivers a frame a period after its capture (as "
        "shipped); 0: the cells at once; no measured figure",
    ),
    Unknown(
        "thin_miss",
        "stereo miss of thin structure (legs)",
        0.25,
        0.75,
        "linear",
        "no measured figure; half the time as shipped, ±½ of it",
    ),
    Unknown(
        "roughness",
        "sonar diffuse share beyond the specular angle",
        0.1,
        0.3,
        "linear",
        "no measured figure; the sensitivity table's 0.1 to 0.3",
    ),
    Unknown(
        "critical_angle",
        "sonar specular angle (°)",
        12.0,
        15.0,
        "linear",
        "Kuc & Siegel; Leonard & Durrant-Whyte: 12-15°",
    ),
    Unknown(
        "slot",
        "sonar firing slot (s)",
        0.029,
        0.062,
        "linear",
        "the ring's range setting, 5 m to the module's 10.7 m; the paper gives neither",
    ),
    Unknown(
        "ring_groups",
        "transducers fired together (1 or 2)",
        0,
        0,
        "sign",
        "one at a time or two opposite (Borenstein & Koren 1995); the paper does not say",
    ),
    Unknown(
        "appearance_noise",
        "door detector's appearance noise",
        0.15,
        0.30,
        "linear",
        "no measured figure; the sensitivity table's 0.15 to 0.3",
    ),
    Unknown(
        "door_fp",
        "door detector's false-positive rate",
        0.05,
        0.40,
        "linear",
        "no measured figure; series 3 draws it per run in this range",
    ),
)


def design(sets: int, seed: int = R.SEED) -> list[dict[str, float]]:
    """``sets`` parameter sets, a Latin hypercube over UNKNOWNS: each parameter's range
    cut into ``sets`` strata, one draw per stratum, strata shuffled per parameter."""
    rng = np.random.default_rng(seed)
    out: list[dict[str, float]] = [{} for _ in range(sets)]
    for u in UNKNOWNS:
        q = (rng.permutation(sets) + rng.random(sets)) / sets
        for k in range(sets):
            if u.kind == "sign":
                v = 1.0 if q[k] >= 0.5 else -1.0
            elif u.kind == "log":
                v = float(u.low * (u.high / u.low) ** q[k])
            else:
                v = float(u.low + (u.high - u.low) * q[k])
            out[k][u.name] = v
    return out


def unit(u: Unknown, v: float) -> float:
    """``v`` scaled to [0, 1] over ``u``'s range (a sign: 0 for −1, 1 for +1)."""
    if u.kind == "sign":
        return (v + 1) / 2
    if u.kind == "log":
        return float(np.log(v / u.low) / np.log(u.high / u.low))
    return (v - u.low) / (u.high - u.low)


def profile_edits(theta: dict[str, float]) -> dict[str, str]:
    """hw1996's keys as ``theta`` sets them (for ``reproduce.write_profile``)."""
    m = theta["odometry"]
    e: dict[str, str] = {}
    for plat in ("labmate", "robuter"):
        sd, sb = theta[f"{plat}_ed_sign"], theta[f"{plat}_eb_sign"]
        e[f"odometry.{plat}.left_scale_error"] = f"{0.002 * m * sd:.8g}"
        e[f"odometry.{plat}.right_scale_error"] = f"{-0.002 * m * sd:.8g}"
        e[f"odometry.{plat}.wheel_base_error"] = f"{0.005 * m * sb:.8g}"
    e["stereo.false_patch"] = f"{theta['false_patch']:.4f}"
    e["stereo.thin_miss"] = f"{theta['thin_miss']:.4f}"
    e["stereo.period"] = f"{theta['stereo_period']:.4f}"
    e["stereo.latency"] = f"{theta['stereo_period'] * theta['latency_share']:.4f}"
    e["sonar.roughness"] = f"{theta['roughness']:.4f}"
    e["sonar.critical_angle_deg"] = f"{theta['critical_angle']:.3f}"
    e["sonar.firing.slot"] = f"{theta['slot']:.4f}"
    e["sonar.firing.per_group"] = "2" if theta["ring_groups"] > 0 else "1"
    e["door_detector.appearance_noise"] = f"{theta['appearance_noise']:.4f}"
    return e


def run_set(out: Path, k: int, theta: dict[str, float], runs: int) -> list[dict[str, Any]]:
    """The `paper` campaign of set ``k`` (read back when ``out`` holds it already)."""
    d = out / f"set-{k:02d}"
    meta = {"theta": theta, "runs": runs, "seed": R.SEED}
    saved = d / "theta.json"
    if saved.exists() and json.loads(saved.read_text(encoding="utf-8")) != meta:
        raise SystemExit(f"{d}: ran with other parameters (theta.json); use another --out")
    prof = R.write_profile(d, f"hw1996-set{k:02d}", profile_edits(theta))
    fp = theta["door_fp"]
    s3 = R.series_variant(
        d,
        "series3",
        "door",
        {
            "noise": "{ sonar_noise = [0.8, 1.5], odometry_slip = [0.8, 1.5], "
            f"door_false_positive = [{fp}, {fp}] }}"
        },
    )
    series = [X.load_series("series1"), X.load_series("series2"), X.load_series(s3)]
    X.run_campaign(
        series,
        runs=runs,
        seed=R.SEED,
        out=d,
        preset="paper",
        plots=False,
        profile=str(prof),
        resume=True,
    )
    saved.write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    return X._read_rows(d / "results.csv")


def fit(thetas: list[dict[str, float]], y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """OLS of ``y`` on the parameters scaled to [0, 1]: (coefficients, their standard
    errors, R²), intercept first."""
    x = np.array([[1.0] + [unit(u, t[u.name]) for u in UNKNOWNS] for t in thetas])
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = y - x @ beta
    dof = max(len(y) - x.shape[1], 1)
    s2 = float(resid @ resid) / dof
    se = np.sqrt(np.diag(s2 * np.linalg.pinv(x.T @ x)))
    r2 = 1 - float(resid @ resid) / float(((y - y.mean()) ** 2).sum())
    return beta, se, r2


def show(u: Unknown, v: float) -> str:
    if u.name == "ring_groups":
        return "2" if v > 0 else "1"
    if u.kind == "sign":
        return "+" if v > 0 else "−"
    return f"{v:.3g}"


#: The two readings of what the paper pools (docs/experiments.md, "The mix of series").
READINGS = (("all groups", lambda rs: rs), ("as reported (Labmate 1-2, Robuter 3)", R.reported))


def set_stats(rs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per reading: successes, runs, mistaken doorways, collisions, and whether the set
    meets the issue's two criteria (interval overlaps 45-50 %; mistaken doorways lead) and
    the paper's "with both systems" (each platform's interval overlaps 45-50 %)."""
    out = []
    for _, pick in READINGS:
        sub = pick(rs)
        k, n = R.rate(sub)
        md, col = R.leading(sub)
        inside = R.overlaps(k, n)
        # "45-50 % success was obtained with both systems": each platform's own rate.
        each = all(
            R.overlaps(*R.rate([r for r in sub if r["platform"] == p]))
            for p in ("labmate", "robuter")
        )
        out.append(
            {
                "k": k,
                "n": n,
                "md": md,
                "col": col,
                "in": inside,
                "both": inside and md > col,
                "each": each,
                "all3": inside and md > col and each,
            }
        )
    return out


def sets_table(thetas: list[dict[str, float]], rows: list[list[dict[str, Any]]]) -> str:
    """One row per set: the parameters that move the rate most, and its outcome."""
    head = {u.name: u for u in UNKNOWNS}
    lines = [
        "| set | odometry × | Ed sign (L, R) | false patch | door FP | pooled, all groups "
        "| as reported | series 3 | mistaken doorways : collisions (all; as reported) "
        "| meets both (all; as reported) | break-even Robuter series-3 share; pooled there |",
        "|---:|---:|:---:|---:|---:|---|---|---|---:|:---:|---|",
    ]
    for k, (t, rs) in enumerate(zip(thetas, rows, strict=True)):
        a, r = set_stats(rs)
        sp = R.split(rs)
        be = f"{100 * sp[0]:.0f} %; {sp[1]:.1f} %" if sp else "none"
        lines.append(
            f"| {k} | {show(head['odometry'], t['odometry'])} "
            f"| {show(head['labmate_ed_sign'], t['labmate_ed_sign'])} "
            f"{show(head['robuter_ed_sign'], t['robuter_ed_sign'])} "
            f"| {t['false_patch']:.3f} | {t['door_fp']:.2f} | {R.pct(a['k'], a['n'])} "
            f"| {R.pct(r['k'], r['n'])} | {R.pct(*R.rate(R.only(rs, 'series3')))} "
            f"| {a['md']} : {a['col']}; {r['md']} : {r['col']} "
            f"| {'yes' if a['both'] else 'no'}; {'yes' if r['both'] else 'no'} | {be} |"
        )
    return "\n".join(lines)


def report(thetas: list[dict[str, float]], rows: list[list[dict[str, Any]]]) -> dict[str, str]:
    """The study's tables (docs/experiments.md sections)."""
    stats = [set_stats(rs) for rs in rows]
    ys = [np.array([100 * s[i]["k"] / s[i]["n"] for s in stats]) for i in range(len(READINGS))]
    lines = [
        "| reading | sets | pooled rate over the sets: min, 5 %, median, 95 %, max "
        "| interval overlaps 45–50 % | mistaken doorways outnumber collisions | both "
        "| each platform's interval overlaps 45–50 % | all three |",
        "|---|---:|---|---:|---:|---:|---:|---:|",
    ]
    for i, (name, _) in enumerate(READINGS):
        q = ", ".join(f"{v:.1f}" for v in np.percentile(ys[i], [0, 5, 50, 95, 100]))
        count = {c: sum(1 for s in stats if s[i][c]) for c in ("in", "both", "each", "all3")}
        lead = sum(1 for s in stats if s[i]["md"] > s[i]["col"])
        lines.append(
            f"| {name} | {len(stats)} | {q} % | {count['in']} | {lead} | {count['both']} "
            f"| {count['each']} | {count['all3']} |"
        )
    summary = "\n".join(lines)
    lines = [
        "| set | false patch | door FP | Labmate 1-2 | Robuter 3 | mistaken doorways : "
        "collisions as run (a third Robuter series 3) | break-even Robuter series-3 share "
        "| pooled at that share | pooled, Robuter series 3 alone "
        "| a share ≥ break-even pools within 45–50 % |",
        "|---:|---:|---:|---|---|---:|---:|---:|---:|:---:|",
    ]
    for k, (t, rs, st) in enumerate(zip(thetas, rows, stats, strict=True)):
        if not st[1]["each"]:
            continue
        lab = [r for r in R.reported(rs) if r["platform"] == "labmate"]
        sp = R.split(rs)
        tail = "none | — | — | no"
        if sp:
            lo, hi = sorted((sp[1], sp[2]))
            ok = lo <= 100 * R.PAPER_RATE[1] and hi >= 100 * R.PAPER_RATE[0]
            tail = f"{100 * sp[0]:.0f} % | {sp[1]:.1f} % | {sp[2]:.1f} % | {'yes' if ok else 'no'}"
        lines.append(
            f"| {k} | {t['false_patch']:.3f} | {t['door_fp']:.2f} | {R.pct(*R.rate(lab))} "
            f"| {R.pct(*R.rate(R.only(rs, 'series3')))} | {st[1]['md']} : {st[1]['col']} "
            f"| {tail} |"
        )
    splits = "\n".join(lines)
    lines = [
        "| parameter | range | why this range | Δ points over the range, all groups [95 % CI] "
        "| as reported [95 % CI] |",
        "|---|---|---|---|---|",
    ]
    fits = [fit(thetas, y) for y in ys]
    for i, u in enumerate(UNKNOWNS, start=1):
        span = "−, +" if u.kind == "sign" else f"{u.low:g} – {u.high:g}"
        if u.name == "ring_groups":
            span = "1, 2"
        cells = [
            f"{b[i]:+.1f} [{b[i] - 1.96 * s[i]:+.1f}, {b[i] + 1.96 * s[i]:+.1f}]"
            for b, s, _ in fits
        ]
        lines.append(f"| {u.what} | {span} | {u.why} | {cells[0]} | {cells[1]} |")
    lines.append(f"| R² of the fit | | | {fits[0][2]:.2f} | {fits[1][2]:.2f} |")
    return {
        "sets": sets_table(thetas, rows),
        "summary": summary,
        "splits": splits,
        "effects": "\n".join(lines),
    }


def figure(thetas: list[dict[str, float]], rows: list[list[dict[str, Any]]], path: Path) -> None:
    """Left: each set's pooled rate (both readings, Wilson intervals) against its door
    detector's false-positive rate (the parameter that carries most), the paper's 45–50 %
    shaded. Right: the sets over the two
    parameters that carry the rate, coloured by the as-reported rate, the sets meeting
    both criteria on that reading ringed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax.axhspan(45, 50, color="0.85", label="the paper: 45–50 %")
    stats = [set_stats(rs) for rs in rows]
    fp = [t["false_patch"] for t in thetas]
    for i, ((name, _), mark) in enumerate(zip(READINGS, "os", strict=True)):
        p = np.array([s[i]["k"] / s[i]["n"] for s in stats])
        ci = np.array([X.wilson(s[i]["k"], s[i]["n"]) for s in stats])
        err = [100 * (p - ci[:, 0]), 100 * (ci[:, 1] - p)]
        door = [t["door_fp"] for t in thetas]
        ax.errorbar(door, 100 * p, yerr=err, fmt=mark, ms=4, capsize=2, label=name, alpha=0.8)
    ax.set_xlabel("door detector false-positive rate")
    ax.set_ylabel("pooled paper success (%)")
    ax.legend(fontsize=8)
    rep = [100 * s[1]["k"] / s[1]["n"] for s in stats]
    sc = bx.scatter(fp, [t["door_fp"] for t in thetas], c=rep, cmap="viridis", s=30)
    both = [k for k, s in enumerate(stats) if s[1]["both"]]
    bx.scatter(
        [fp[k] for k in both],
        [thetas[k]["door_fp"] for k in both],
        s=160,
        facecolors="none",
        edgecolors="red",
        label="meets both criteria (as reported)",
    )
    fig.colorbar(sc, ax=bx, label="as-reported pooled success (%)")
    bx.set_xlabel("stereo false-match patches per frame")
    bx.set_ylabel("door detector false-positive rate")
    bx.legend(fontsize=8, loc="upper right")
    fig.suptitle(f"{len(thetas)} parameter sets (Latin hypercube, seed {R.SEED}), paper preset")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out/uncertainty")
    ap.add_argument("--sets", type=int, default=SETS)
    ap.add_argument("--runs", type=int, default=RUNS, help="per series and platform, per set")
    ap.add_argument("--write", metavar="DOC")
    a = ap.parse_args(argv)
    if a.sets < len(UNKNOWNS) + 2:
        ap.error(f"--sets must be at least {len(UNKNOWNS) + 2} to fit {len(UNKNOWNS)} parameters")
    out = Path(a.out)
    thetas = design(a.sets)
    rows = [run_set(out, k, t, a.runs) for k, t in enumerate(thetas)]
    sections = report(thetas, rows)
    img = out / "uncertainty.png"
    figure(thetas, rows, img)
    (out / "report.json").write_text(
        json.dumps({"thetas": thetas, "sections": sections}, indent=2), encoding="utf-8"
    )
    for name, text in sections.items():
        print(f"\n## {name}\n{text}")
    if a.write:
        doc = Path(a.write)
        (doc.parent / "img").mkdir(exist_ok=True)
        figure(thetas, rows, doc.parent / "img" / "uncertainty.png")
        write_sections(doc, "uncertainty", sections)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
