"""The installed package is self-contained: worlds, series, profiles and the prelude ship in it.

The wheel is built (``maturin build --release``, incremental on the checkout's ``target/``),
installed into a fresh venv in a temporary directory outside the checkout, and ``tdl run``
and ``tdl experiment`` are run from another temporary directory: nothing may be read from
the source tree. The dependencies (click, numpy, matplotlib, …) are not downloaded: the
fresh venv sees the test interpreter's site-packages through a ``.pth`` line, which adds
that directory to ``sys.path`` *after* the venv's own (and, being a plain path, does not run
the ``.pth`` files in it: the editable ``tdlkit.pth`` of ``maturin develop`` stays inert).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tdlkit import data

ROOT = Path(__file__).resolve().parent.parent
PRELUDE = ROOT / "crates" / "tdlkit-lang" / "src" / "prelude.tdl"
TASK = "Agent := Init ; (Bumper # (Plan<goal> ; (GoTo(goal) # Detect)));\n"


def test_the_packaged_prelude_is_the_engines_prelude() -> None:
    """One source: the package's read-only copy is byte-identical to the one the engine
    embeds (``cp crates/tdlkit-lang/src/prelude.tdl python/tdlkit/data/prelude.tdl``)."""
    import tdlkit

    shipped = data.prelude_path().read_text(encoding="utf-8")
    assert shipped == PRELUDE.read_text(encoding="utf-8")
    embedded = dict(tdlkit.parse("T := Init;")._inner.sources())["<prelude>"]
    assert shipped == embedded


def test_names_resolve_in_the_package_data() -> None:
    from tdlkit.run import world_path
    from tdlkit.series import load_series

    assert world_path("grasp-lab") == data.worlds_dir() / "grasp-lab.toml"
    s = load_series("series1")
    assert Path(s.source).parent == data.series_dir()
    assert Path(s.task_file) == data.series_dir() / "campaigns.tdl"
    assert Path(s.preset("paper").profile) == data.profiles_dir() / "hw1996.toml"
    # Data directories hold data only (no stray modules the wheel would carry).
    for d in (data.worlds_dir(), data.series_dir(), data.profiles_dir()):
        assert {p.suffix for p in d.iterdir()} <= {".toml", ".tdl"}, d


def _run(argv: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    p = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, (argv, p.stdout[-2000:], p.stderr[-4000:])
    assert "Traceback" not in p.stderr, p.stderr[-4000:]
    return p


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The ``bin`` directory of a fresh venv holding only the built wheel."""
    tmp = tmp_path_factory.mktemp("installed")
    assert ROOT not in tmp.parents
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    maturin = Path(sys.executable).parent / "maturin"
    _run(
        [str(maturin), "build", "--release", "--quiet", "--out", str(tmp / "wheels")],
        ROOT,
        env,
    )
    (wheel,) = (tmp / "wheels").glob("tdlkit-*.whl")
    _run([sys.executable, "-m", "venv", "--without-pip", str(tmp / "venv")], tmp, env)
    python = tmp / "venv" / "bin" / "python"
    _run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
         "--no-index", "--no-deps", str(wheel)],
        tmp,
        env,
    )  # fmt: skip
    site = _run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env
    ).stdout.strip()
    (Path(site) / "_tdlkit_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return tmp / "venv" / "bin"


def test_the_installed_wheel_runs_a_task_and_a_campaign_outside_the_checkout(
    installed: Path, tmp_path: Path
) -> None:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "VIRTUAL_ENV", "TDLKIT_WORLDS")
    }
    work = tmp_path / "work"
    work.mkdir()
    assert ROOT not in work.parents
    where = _run(
        [str(installed / "python"), "-c",
         "import tdlkit, tdlkit.data, tdlkit._core; "
         "print(tdlkit.__file__); print(tdlkit.data.root()); print(tdlkit._core.__file__)"],
        work,
        env,
    ).stdout.split()  # fmt: skip
    for path in where:
        assert Path(path).is_relative_to(installed.parent), (path, installed)
        assert not Path(path).is_relative_to(ROOT), path
    prelude = _run(
        [str(installed / "python"), "-c",
         "import tdlkit, tdlkit.data; "
         "src = dict(tdlkit.parse('T := Init;')._inner.sources())['<prelude>']; "
         "print(tdlkit.data.prelude_path().read_text(encoding='utf-8') == src)"],
        work,
        env,
    ).stdout.strip()  # fmt: skip
    assert prelude == "True"

    (work / "delivery.tdl").write_text(TASK)
    tdl = str(installed / "tdl")
    _run(
        [tdl, "run", "delivery.tdl", "--world", "grasp-lab", "--platform", "labmate",
         "--seed", "1", "--out", "out/run"],
        work,
        env,
    )  # fmt: skip
    summary = json.loads((work / "out" / "run" / "summary.json").read_text())
    assert summary["status"] == "success" and summary["goal_reached"]
    world = Path(summary["provenance"]["world"])
    assert world.name == "grasp-lab.toml" and world.is_relative_to(installed.parent), world
    for name in ("trace.jsonl", "run.mcap", "figure.png"):
        assert (work / "out" / "run" / name).stat().st_size > 0, name

    _run(
        [tdl, "experiment", "series1", "--runs", "2", "--workers", "1", "--platform",
         "labmate", "--out", "out/exp"],
        work,
        env,
    )  # fmt: skip
    rows = (work / "out" / "exp" / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 2, rows
    campaign = json.loads((work / "out" / "exp" / "summary.json").read_text())
    assert campaign["runs"] == 2 and campaign["preset"] == "paper"
    assert (work / "out" / "exp" / "success_rates.png").stat().st_size > 0
