"""The harness from Python against the command line: plan, sweep, coverage, cross-check and
lammps_run give the CLI's numbers and files, and each kind of failure raises its own class.
Run by scripts/test.sh (GRANCLUST_BIN names the CLI; LAMMPS is installed there, and the LAMMPS
tests are skipped only where `lmp` is not on PATH and GRANCLUST_REQUIRE_LAMMPS is unset)."""

import csv
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import granclust

BIN = os.environ.get("GRANCLUST_BIN", "granclust")
SCENES = Path(__file__).resolve().parents[2] / "scenes"
HAVE_LAMMPS = shutil.which("lmp") is not None
# Skipped without `lmp` only where LAMMPS is not required: under scripts/test.sh a missing
# `lmp` fails the test instead.
needs_lammps = pytest.mark.skipif(
    not HAVE_LAMMPS and not os.environ.get("GRANCLUST_REQUIRE_LAMMPS"), reason="lmp is not on PATH"
)

# N = 150 in R = 25 d: about a second a run.
SMALL = [("particles.n", 150), ("container.radius", 25), ("run.warmup", 5), ("run.production", 100),
         ("run.snapshot_interval", 2)]
# LAMMPS: N = 60 in R = 12 d, kn = 1e4, 120 time units: a few seconds.
TINY_LAMMPS = [("particles.n", 60), ("container.radius", 12), ("run.warmup", 20), ("run.production", 100),
               ("run.snapshot_interval", 10), ("lammps.kn", 1e4)]


@pytest.fixture
def tmp():
    with tempfile.TemporaryDirectory(prefix="granclust-it-py-") as d:
        yield Path(d)


def scene_of(pairs, base=None):
    s = base or granclust.Scene.default()
    for k, v in pairs:
        s = s.set(k, v)
    return s


def sets(pairs):
    return [a for k, v in pairs for a in ("--set", f"{k}={v}")]


def cli(*args):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_plan_is_the_cli_plan(tmp):
    p = granclust.plan(None, [8000, 10000], target="sigma:0.05", cores=2)
    o = cli("plan", "--n", "8000,10000", "--target", "sigma:0.05", "--cores", "2", "--out", tmp)
    assert o.returncode == 0, o.stderr
    assert p.report == json.loads((tmp / "plan.json").read_text())
    assert p.markdown == o.stdout
    # One row per (N, candidate); the chosen ones are those plan.md marks.
    c = p.candidates
    assert len(c["n"]) == sum(len(e["candidates"]) for e in p.report["entries"])
    chosen = [(int(n), e, tc) for n, e, tc, ch in zip(c["n"], c["engine"], c["tc"], c["chosen"]) if ch]
    assert chosen == [(8000, "native", 1e-6), (10000, "native", 1e-6)], chosen
    assert p.total_core_hours == pytest.approx(sum(x["core_hours"] for x in p.chosen), rel=1e-12)
    # A range string is the CLI's.
    assert granclust.plan(None, "8000:10000:2000", cores=2).report["entries"][1]["n"] == 10000


def test_sweep_is_the_cli_sweep_and_resumes(tmp):
    scene = scene_of(SMALL)
    sw = granclust.sweep(scene, [100, 150], tmp / "py", seeds=2, jobs=2)
    o = cli("sweep", "--n", "100,150", "--seeds", "2", "--jobs", "2", "--out", tmp / "cli", *sets(SMALL))
    assert o.returncode == 0, o.stderr
    rows = read_csv(tmp / "cli" / "sweep.csv")
    assert sw.failures == [] and list(sw.runs["n"]) == [float(r["n"]) for r in rows]
    for q in ("n_max_over_nc", "sigma_over_R", "collisions"):
        # Same seeds, same scene: the same trajectories, so the same numbers.
        assert np.array_equal(sw.runs[q], [float(r[q]) for r in rows]), q
    by_n = read_csv(tmp / "cli" / "sweep_by_n.csv")
    assert np.array_equal(sw.by_n["sigma_over_R"], [float(r["sigma_over_R"]) for r in by_n])
    assert sw.runs["status"] == ["completed"] * 4
    # A second call finds every run finished and runs nothing: the same rows, no new bytes.
    before = (tmp / "py" / "runs" / "native-n100-s1" / "snapshots.bin").stat().st_mtime_ns
    again = granclust.sweep(scene, [100, 150], tmp / "py", seeds=2, jobs=2)
    assert np.array_equal(again.runs["sigma_over_R"], sw.runs["sigma_over_R"])
    assert (tmp / "py" / "runs" / "native-n100-s1" / "snapshots.bin").stat().st_mtime_ns == before


def test_coverage_is_the_cli_study(tmp):
    scene = scene_of(SMALL)
    rows = granclust.coverage(scene, tmp / "py", seeds=4, jobs=2)
    o = cli("coverage", "--seeds", "4", "--jobs", "2", "--out", tmp / "cli", *sets(SMALL))
    assert o.returncode == 0, o.stderr
    want = read_csv(tmp / "cli" / "coverage.csv")
    assert rows["quantity"] == [r["quantity"] for r in want]
    assert np.array_equal(rows["coverage"], [float(r["coverage"] or "nan") for r in want], equal_nan=True)
    assert "sigma_over_R" in rows["quantity"]


def test_cross_check_of_finished_runs_is_the_cli_report(tmp):
    base = granclust.Scene.from_file(SCENES / "crosscheck-small.toml").set("run.production", 600)
    a = tmp / "a"
    b = tmp / "b"
    granclust.run(base, out=a)
    granclust.run(base.set("run.seed", 4), out=b)
    cc = granclust.cross_check(None, tmp / "py", native=[a], lammps=[b])
    o = cli("cross-check", "--native", a, "--lammps", b, "--out", tmp / "cli")
    assert o.returncode in (0, 1), o.stderr
    assert cc.report == json.loads((tmp / "cli" / "crosscheck.json").read_text())
    assert cc.agree == (o.returncode == 0)
    # The verdicts carry the runs' own numbers.
    an_a = granclust.RunDir(a).summary["analysis"]
    an_b = granclust.RunDir(b).summary["analysis"]
    t = cc["mean_temperature_over_T0"]
    assert (t.native, t.lammps) == (an_a["mean_temperature_over_T0"], an_b["mean_temperature_over_T0"])
    assert t.difference == pytest.approx(t.native - t.lammps, abs=1e-15)
    assert t.outcome in ("agree", "disagree", "inconclusive")
    # The profile comparison is crosscheck.csv, column by column.
    prof = read_csv(tmp / "cli" / "crosscheck.csv")
    assert np.array_equal(cc.profile["r_mid_over_R"], [float(r["r_mid_over_R"]) for r in prof])
    assert np.array_equal(cc.profile["n_over_nc_native"], [float(r["n_over_nc_native"]) for r in prof])
    # A scene with finished runs is refused, as on the command line.
    with pytest.raises(granclust.InputError):
        granclust.cross_check(base, tmp / "py2", native=[a], lammps=[b])


@needs_lammps
def test_lammps_run_is_the_cli_run(tmp):
    scene = scene_of(TINY_LAMMPS)
    summary = granclust.lammps_run(scene, tmp / "py")
    o = cli("lammps-run", "--out", tmp / "cli", *sets(TINY_LAMMPS))
    assert o.returncode == 0, o.stderr
    assert summary["engine"] == "lammps" and summary["snapshots_written"] == 11
    cli_summary = json.loads((tmp / "cli" / "summary.json").read_text())
    assert summary["scene"] == cli_summary["scene"]
    # The same deck and seed: LAMMPS on one rank writes the same trajectory.
    for name in ("in.granclust", "timeseries.csv"):
        assert (tmp / "py" / name).read_bytes() == (tmp / "cli" / name).read_bytes(), name
    rd = granclust.RunDir(tmp / "py")
    assert rd.snapshots.shape == (11, 60, 4)


def test_each_failure_has_its_class(tmp):
    # Bad input: the CLI's message, naming the value and what is allowed.
    with pytest.raises(granclust.InputError, match="nmax:REL"):
        granclust.plan(None, [2761], target="speed:3")
    with pytest.raises(granclust.InputError, match="max_hours = -1"):
        granclust.coverage(scene_of(SMALL), tmp / "c", seeds=4, max_hours=-1)
    with pytest.raises(granclust.GranclustError):
        granclust.sweep(scene_of(SMALL), "abc", tmp / "s")
    assert not (tmp / "s").exists(), "bad input leaves nothing behind"
    # A missing LAMMPS.
    with pytest.raises(granclust.LammpsNotFoundError):
        granclust.lammps_run(scene_of(TINY_LAMMPS), tmp / "l", lmp=tmp / "no-such-lmp")
    with pytest.raises(granclust.LammpsNotFoundError):
        granclust.cross_check(scene_of(SMALL), tmp / "cc", lmp=tmp / "no-such-lmp")
    # Damaged data: a finished run whose series was cut short.
    granclust.run(scene_of(SMALL), out=tmp / "r")
    series = tmp / "r" / "timeseries.csv"
    series.write_bytes(series.read_bytes()[:-200])
    with pytest.raises(granclust.DamagedDataError):
        granclust.cross_check(None, tmp / "cc2", native=[tmp / "r"], lammps=[tmp / "r"])
    # A job the planner prices above max_hours is refused before it starts.
    with pytest.raises(granclust.InputError, match="max_hours"):
        granclust.sweep(None, [2761], tmp / "long", seeds=8, max_hours=0.001)
