"""experiments/uncertainty.py: the design, the profiles it writes, the sets it runs, the fit."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import tomllib
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from tdlkit import _core
from tdlkit.run import world_path

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


@pytest.fixture(scope="module")
def unc() -> ModuleType:
    sys.path.insert(0, str(EXPERIMENTS))
    spec = importlib.util.spec_from_file_location("uncertainty", EXPERIMENTS / "uncertainty.py")
    assert spec is not None and spec.loader is not None
    m = importlib.util.module_from_spec(spec)
    sys.modules["uncertainty"] = m  # its dataclass resolves annotations in its module
    spec.loader.exec_module(m)
    return m


def test_the_design_is_a_seeded_latin_hypercube_inside_every_range(unc: ModuleType) -> None:
    sets = 20
    d = unc.design(sets)
    assert d == unc.design(sets), "the same seed gives the same sets"
    assert d != unc.design(sets, seed=1)
    for u in unc.UNKNOWNS:
        vs = [t[u.name] for t in d]
        if u.kind == "sign":
            assert set(vs) <= {-1.0, 1.0}
            # Stratified: half the strata lie above ½, so the signs split evenly (±1).
            assert abs(sum(vs)) <= 2, (u.name, vs)
            continue
        assert all(u.low <= v <= u.high for v in vs), u.name
        # One draw per stratum of the (log-)range.
        strata = sorted(int(unc.unit(u, v) * sets - 1e-6) for v in vs)
        assert strata == list(range(sets)), (u.name, strata)


def test_a_set_profile_carries_its_parameters_and_the_simulator_accepts_it(
    unc: ModuleType, tmp_path: Path
) -> None:
    import reproduce as R

    theta = unc.design(16)[3]
    p = R.write_profile(tmp_path, "set", unc.profile_edits(theta))
    _core.check_profile(str(p))
    t = tomllib.loads(p.read_text(encoding="utf-8"))
    m = theta["odometry"]
    for plat in ("labmate", "robuter"):
        o = t["odometry"][plat]
        sd = theta[f"{plat}_ed_sign"]
        assert o["left_scale_error"] == pytest.approx(0.002 * m * sd, abs=1e-6)
        assert o["right_scale_error"] == pytest.approx(-0.002 * m * sd, abs=1e-6)
        assert o["wheel_base_error"] == pytest.approx(0.005 * m * theta[f"{plat}_eb_sign"])
    assert t["stereo"]["false_patch"] == pytest.approx(theta["false_patch"], abs=1e-4)
    assert t["stereo"]["thin_miss"] == pytest.approx(theta["thin_miss"], abs=1e-4)
    assert t["stereo"]["period"] == pytest.approx(theta["stereo_period"], abs=1e-4)
    assert t["stereo"]["latency"] == pytest.approx(
        theta["stereo_period"] * theta["latency_share"], abs=1e-4
    )
    assert t["sonar"]["critical_angle_deg"] == pytest.approx(theta["critical_angle"], abs=1e-3)
    assert t["sonar"]["firing"]["per_group"] == (2 if theta["ring_groups"] > 0 else 1)
    assert t["door_detector"]["appearance_noise"] == pytest.approx(
        theta["appearance_noise"], abs=1e-4
    )
    # Every other value stays hw1996's.
    shipped = tomllib.loads(R.PROFILE.read_text(encoding="utf-8"))
    assert t["sonar"]["cone_deg"] == shipped["sonar"]["cone_deg"]
    assert t["stereo"]["patch_cells"] == shipped["stereo"]["patch_cells"]


def test_a_set_runs_the_paper_campaign_and_keeps_its_parameters(
    unc: ModuleType, tmp_path: Path
) -> None:
    theta = unc.design(16)[0]
    rows = unc.run_set(tmp_path, 0, theta, runs=1)
    groups = {(r["series"], r["platform"]) for r in rows}
    assert groups == {
        ("series1", "labmate"),
        ("series1", "robuter"),
        ("series2", "labmate"),
        ("series2", "robuter"),
        ("series3", "robuter"),
    }
    assert all(r["preset"] == "paper" for r in rows)
    d = tmp_path / "set-00"
    assert json.loads((d / "theta.json").read_text())["theta"] == theta
    # Series 3 ran with the set's door false-positive rate, fixed.
    s3 = (d / "series3-door.toml").read_text(encoding="utf-8")
    assert f"door_false_positive = [{theta['door_fp']}, {theta['door_fp']}]" in s3
    # Read back, not rerun; other parameters into the same directory are refused.
    assert unc.run_set(tmp_path, 0, theta, runs=1) == rows
    with pytest.raises(SystemExit, match="other parameters"):
        unc.run_set(tmp_path, 0, {**theta, "door_fp": 0.3}, runs=1)


def test_the_fit_recovers_known_effects(unc: ModuleType) -> None:
    thetas = unc.design(40)
    door = next(u for u in unc.UNKNOWNS if u.name == "door_fp")
    odo = next(u for u in unc.UNKNOWNS if u.name == "odometry")
    y = np.array(
        [50 - 30 * unc.unit(door, t["door_fp"]) + 8 * unc.unit(odo, t["odometry"]) for t in thetas]
    )
    beta, se, r2 = unc.fit(thetas, y)
    names = [u.name for u in unc.UNKNOWNS]
    assert beta[0] == pytest.approx(50)
    assert beta[1 + names.index("door_fp")] == pytest.approx(-30)
    assert beta[1 + names.index("odometry")] == pytest.approx(8)
    assert r2 == pytest.approx(1.0)
    assert np.all(se < 1e-6)


def _row(series: str, platform: str, cause: str = "") -> dict[str, object]:
    return {
        "series": series,
        "platform": platform,
        "status": "failure" if cause else "success",
        "goal_occupied": False,
        "failure_cause": cause,
    }


def test_the_break_even_split_weighs_the_groups_the_paper_reports(unc: ModuleType) -> None:
    import reproduce as R

    # Labmate series 1-2: 10 runs, 4 collisions; Robuter series 3: 10 runs, 5 mistaken
    # doorways. Mistaken doorways lead from w·0.5 > (1 − w)·0.4 on: w = 4/9.
    lab = [_row("series1", "labmate", "collision")] * 2 + [_row("series1", "labmate")] * 3
    lab += [_row("series2", "labmate", "collision")] * 2 + [_row("series2", "labmate")] * 3
    s3 = [_row("series3", "robuter", "mistaken-doorway")] * 5 + [_row("series3", "robuter")] * 5
    # The Robuter's series 1-2 are not among the reported groups and change nothing.
    other = [_row("series2", "robuter", "collision")] * 7
    w, pooled, alone = R.split(lab + s3 + other)
    assert w == pytest.approx(4 / 9)
    assert pooled == pytest.approx(100 * ((5 / 9) * 0.6 + (4 / 9) * 0.5))
    assert alone == pytest.approx(50.0)
    # No share makes mistaken doorways lead when series 3 collides more than it mistakes.
    s3_bad = [_row("series3", "robuter", "collision")] * 5 + [_row("series3", "robuter")] * 5
    assert R.split(lab + s3_bad) is None
    # The bootstrap interval holds the point estimate and is the same for the same seed.
    many = (lab + s3) * 10
    w_many = R.split(many)[0]
    (wlo, whi), (plo, phi) = R.split_interval(many, draws=400)
    assert wlo < w_many < whi and plo < R.split(many)[1] < phi
    assert R.split_interval(many, draws=400) == ((wlo, whi), (plo, phi))
    assert R.split_interval(lab + s3_bad) is None


def test_the_exact_odometry_profile_errs_in_nothing(tmp_path: Path) -> None:
    # reproduce.py's drift table reruns the paper campaign with this profile: the same
    # hardware but odometry that follows the robot exactly, on both platforms.
    sys.path.insert(0, str(EXPERIMENTS))
    import reproduce as R

    p = R.exact_odometry_profile(tmp_path)
    _core.check_profile(str(p))
    t = tomllib.loads(p.read_text(encoding="utf-8"))
    shipped = tomllib.loads(R.PROFILE.read_text(encoding="utf-8"))
    assert {k: v for k, v in t.items() if k != "odometry"} == {
        k: v if k != "profile" else {**v, "name": "exact-odometry"}
        for k, v in shipped.items()
        if k != "odometry"
    }

    def odometry_error(profile: Path, plat: str) -> tuple[float, float]:
        """Position and heading error of the odometry after an S-bend of 2.4 m."""
        sim = _core.Simulation(str(world_path("grasp-lab")), 3, str(profile))
        r = sim.add_robot("A", plat, (0.0, -4.0, 1.0))
        for k in range(60):
            sim.command(r, 0.4, 0.5 if k < 30 else -0.3)
            sim.step(0.1)
        (x, y, th), (tx, ty, tth) = sim.sense(r)[1], sim.true_pose(r)
        return math.hypot(x - tx, y - ty), abs(th - tth)

    for plat in ("labmate", "robuter"):
        # No error term: the heading is exact, the position differs by the integration
        # scheme alone (0.14 mm over these 2.4 m).
        d, dth = odometry_error(p, plat)
        assert dth < 1e-9 and d < 1e-3, plat
    # And the shipped profile's odometry does drift on the same path.
    d, dth = odometry_error(R.PROFILE, "labmate")
    assert d > 0.01 and dth > 0.01


def test_the_bound_on_the_cause_order_is_the_wilson_overlap_at_the_runs_as_drawn(
    unc: ModuleType,
) -> None:
    import reproduce as R

    from tdlkit.experiment import wilson

    def overlaps(k: int, n: int) -> bool:
        lo, hi = wilson(k, n)
        return lo <= 0.50 and hi >= 0.45

    # The bounds are tight: one success more (fewer) leaves the paper's 45-50 %.
    for n in (20, 200, 400):
        fewest, most = R.overlapping(n)
        assert overlaps(fewest, n) and overlaps(most, n)
        assert not overlaps(fewest - 1, n) and not overlaps(most + 1, n)
        assert fewest / n < 0.45 and most / n > 0.50
    # 20 Labmate runs, 2 goals occupied, 4 successes; 20 series-3 runs, 9 successes.
    lab = [_row("series1", "labmate", "collision")] * 10 + [_row("series1", "labmate")] * 4
    lab += [_row("series2", "labmate", "stuck")] * 4
    lab += [{**_row("series2", "labmate", "goal-in-obstacle"), "goal_occupied": True}] * 2
    s3 = [_row("series3", "robuter", "mistaken-doorway")] * 11 + [_row("series3", "robuter")] * 9
    # The Robuter's series 1-2 are not among the reported groups and change nothing.
    other = [_row("series1", "robuter", "collision")] * 30
    table = R.bound_section(lab + s3 + other).splitlines()
    _, lab_most = R.overlapping(20)
    s3_fewest, _ = R.overlapping(20)
    assert f"at most {lab_most} " in table[2]
    assert f"at least {20 - lab_most - 2} (2 goals occupied by design)" in table[2]
    assert "4 successes; 14 free failures, 10 of them `collision`" in table[2]
    assert f"at least {s3_fewest} " in table[3] and f"at most {20 - s3_fewest}," in table[3]
    assert "9 successes; 11 mistaken doorways" in table[3]
