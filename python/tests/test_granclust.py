"""The granclust Python module against the command line and the Rust readers: a run from Python
is the CLI's run byte for byte, the snapshot array is what the Rust reader returns, errors carry
the CLI's messages, theory and stability match the CLI's files. Run by scripts/test.sh with
GRANCLUST_BIN naming the CLI built by the Rust tests."""

import csv
import json
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import granclust
from granclust import _native

BIN = os.environ.get("GRANCLUST_BIN", "granclust")

# N = 150 in R = 25 d for 100 time units, 51 frames: about a second.
SMALL = [("particles.n", 150), ("container.radius", 25), ("run.warmup", 5), ("run.production", 100),
         ("run.snapshot_interval", 2)]


@pytest.fixture
def tmp():
    # Under the prefix scripts/test.sh checks for leftovers; removed however the test ends.
    with tempfile.TemporaryDirectory(prefix="granclust-it-py-") as d:
        yield Path(d)


def small_scene(seed=1):
    s = granclust.Scene.default()
    for k, v in SMALL + [("run.seed", seed)]:
        s = s.set(k, v)
    return s


def cli(*args):
    return subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)


def test_a_run_from_python_is_the_cli_run_byte_for_byte(tmp):
    summary = granclust.run(small_scene(), out=tmp / "py")
    sets = [a for k, v in SMALL for a in ("--set", f"{k}={v}")]
    o = cli("run", "--out", tmp / "cli", *sets, "--set", "run.seed=1")
    assert o.returncode == 0, o.stderr
    for name in ["timeseries.csv", "snapshots.bin", "final_state.bin", "profile.csv", "com_pdf.csv", "com_acf.csv"]:
        assert (tmp / "py" / name).read_bytes() == (tmp / "cli" / name).read_bytes(), name
    cli_summary = json.loads((tmp / "cli" / "summary.json").read_text())
    assert summary["run_id"] == cli_summary["run_id"]
    assert summary["files"] == cli_summary["files"]
    assert summary["collisions"] == cli_summary["collisions"] > 0
    # Another seed is another trajectory.
    other = granclust.run(small_scene(seed=2), out=tmp / "seed2")
    assert other["run_id"] != summary["run_id"]
    assert (tmp / "seed2" / "snapshots.bin").read_bytes() != (tmp / "py" / "snapshots.bin").read_bytes()


def test_run_dir_arrays_are_what_the_rust_readers_return(tmp):
    granclust.run(small_scene(), out=tmp / "r")
    rd = granclust.RunDir(tmp / "r")
    snaps = rd.snapshots
    assert isinstance(snaps, np.memmap) or isinstance(snaps.base, np.memmap)
    assert snaps.shape == (51, 150, 4) and snaps.dtype == np.float32
    for k in (0, 25, 50):
        t, flat = _native.read_frame(str(tmp / "r" / "snapshots.bin"), k)
        assert rd.times[k] == t
        assert np.array_equal(snaps[k].astype(np.float64).ravel(), np.array(flat))
    # The series is timeseries.csv, column for column.
    with open(tmp / "r" / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    series = rd.series
    assert len(series) == len(rows)
    for name in series.dtype.names:
        assert np.array_equal(series[name], np.array([float(r[name]) for r in rows])), name
    # The analysis is the one the run wrote: profile.csv and summary.json's analysis.
    prof = rd.profile()
    with open(tmp / "r" / "profile.csv") as f:
        prow = list(csv.DictReader(f))
    assert set(prof) == set(prow[0])
    for name in ("r_mid_over_R", "n_over_nc_com", "n_over_nc_com_error"):
        assert np.allclose(prof[name], [float(r[name]) for r in prow], rtol=1e-12, atol=0), name
    an = rd.analysis()
    assert an["n_max_over_nc"] == rd.summary["analysis"]["n_max_over_nc"]
    pdf = rd.com_pdf()
    assert np.all(pdf[next(iter(pdf))] >= 0)
    # The centre of mass from the memory-mapped snapshots is the mean position.
    com = snaps[:, :, :2].astype(np.float64).mean(axis=1)
    assert com.shape == (51, 2)


def test_errors_carry_the_cli_messages(tmp):
    o = cli("scene", "check", "--set", "particles.nn=3")
    assert o.returncode == 2
    message = o.stderr.strip().removeprefix("granclust: error: ")
    with pytest.raises(granclust.GranclustError) as e:
        granclust.Scene.default().set("particles.nn", 3)
    assert str(e.value) == message
    o = cli("scene", "check", "--set", "collisions.restitution=1.5")
    with pytest.raises(granclust.GranclustError) as e:
        granclust.Scene.default().set("collisions.restitution", 1.5)
    assert str(e.value) == o.stderr.strip().removeprefix("granclust: error: ")
    # A directory that is not a run, and a run whose files were mixed, are refused.
    with pytest.raises(granclust.InputError, match="does not exist"):
        granclust.RunDir(tmp / "nothing")
    granclust.run(small_scene(), out=tmp / "a", analyze=False)
    granclust.run(small_scene(seed=2), out=tmp / "b", analyze=False)
    (tmp / "a" / "timeseries.csv").write_bytes((tmp / "b" / "timeseries.csv").read_bytes())
    with pytest.raises(granclust.DamagedDataError, match="mixes runs: timeseries.csv"):
        granclust.RunDir(tmp / "a")
    # A finished run is not overwritten without force; the message names the keyword, not the
    # command line's flag.
    with pytest.raises(granclust.InputError, match=r"pass force=True to replace it") as e:
        granclust.run(small_scene(), out=tmp / "b")
    assert "--force" not in str(e.value) and "choose another out " in str(e.value)


def test_theory_and_stability_are_the_cli_numbers(tmp):
    th = granclust.theory(granclust.Scene.default(), points=200)
    o = cli("theory", "--points", 200, "--out", tmp / "th")
    assert o.returncode == 0, o.stderr
    with open(tmp / "th" / "theory_profile.csv") as f:
        rows = list(csv.DictReader(f))
    assert np.array_equal(th["grossman"]["r_over_R"], [float(r["r_over_R"]) for r in rows])
    assert np.array_equal(th["grossman"]["n_over_nc"], [float(r["n_over_nc_grossman"]) for r in rows])
    assert np.array_equal(th["enskog"]["T_over_T0"], [float(r["T_over_T0_enskog"]) for r in rows])
    report = json.loads((tmp / "th" / "theory.json").read_text())
    assert th["report"]["lambda"] == report["lambda"] and th["report"]["f"] == report["f"]
    # Marginal stability: the CLI's k(f) at the same Λ and f, where a mode exists.
    o = cli("stability", "--lambda", 1e4, "--points", 6, "--out", tmp / "st")
    assert o.returncode == 0, o.stderr
    with open(tmp / "st" / "stability_kf.csv") as f:
        st = list(csv.DictReader(f))
    ks = granclust.stability(1e4, [float(r["f"]) for r in st])
    want = np.array([float(r["k_shooting"]) for r in st])
    assert np.isfinite(want).sum() >= 2, want
    assert np.array_equal(np.isnan(ks), np.isnan(want))
    assert np.allclose(ks[np.isfinite(want)], want[np.isfinite(want)], rtol=1e-12, atol=0)
    best = granclust.k_max(1e4)
    assert best is not None and best[0] >= np.nanmax(ks) * (1 - 1e-3)
    with pytest.raises(granclust.GranclustError, match="relations"):
        granclust.theory(relations="bogus")


def test_the_example_computes_the_com_pdf_granclust_computes(tmp):
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "examples" / "com_pdf.py"
    spec = importlib.util.spec_from_file_location("com_pdf_example", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    granclust.run(small_scene(), out=tmp / "r")
    rd = granclust.RunDir(tmp / "r")
    mid, counts, pdf, gauss, sigma = example.com_pdf(rd)
    ours = rd.com_pdf()
    # numpy, from timeseries.csv, bins and counts as the Rust analysis does: the same numbers.
    assert np.array_equal(counts, ours["count"])
    assert np.allclose(pdf, ours["pdf"], rtol=1e-12, atol=0)
    assert np.allclose(mid, ours["r_mid_over_R"], rtol=1e-12, atol=0)
    assert sigma == pytest.approx(rd.analysis()["com"]["sigma_over_R"], rel=0.05)
    o = subprocess.run([os.sys.executable, str(path), str(tmp / "r"), "--no-plot"], capture_output=True, text=True)
    assert o.returncode == 0 and "granclust block estimate" in o.stdout, o.stderr


CTRL_C_SCRIPT = """
import signal, sys, granclust
# Python leaves SIGINT ignored when its parent ignored it (a shell's background job does);
# a user's Ctrl-C is what this test stands for, so the child takes the default handler.
signal.signal(signal.SIGINT, signal.default_int_handler)
s = granclust.Scene.default()
for k, v in [("particles.n", 150), ("container.radius", 25), ("run.warmup", 5), ("run.production", 300000),
             ("run.snapshot_interval", 100)]:
    s = s.set(k, v)
print("READY", flush=True)
try:
    granclust.run(s, out=sys.argv[1])
except KeyboardInterrupt as e:
    print("INTERRUPTED:", e, flush=True)
    sys.exit(3)
print("FINISHED", flush=True)
"""


def test_ctrl_c_stops_a_run_at_a_checkpoint_that_resumes_to_the_same_bytes(tmp):
    import signal
    import time

    out = tmp / "int"
    p = subprocess.Popen([os.sys.executable, "-c", CTRL_C_SCRIPT, str(out)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "READY"
    # The run takes about 7 s on an idle 2-core machine (3e5 time units at ~4e4 per second):
    # interrupt it once it is writing, a second in, so a fast machine cannot finish first.
    deadline = time.monotonic() + 60
    while not (out / "timeseries.csv.partial").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    text, _ = p.communicate(timeout=60)
    assert p.returncode == 3, text
    # Where the checkpoint is and how to continue, as Python says it (KeyboardInterrupt caught
    # it: RunInterrupted is one).
    assert "checkpoint written to" in text and f"granclust.resume({str(out)!r}" in text.replace('"', "'"), text
    assert (out / "checkpoint.bin").exists() and not (out / "summary.json").exists()
    # Python works on after the interrupt, and the resumed run is the uninterrupted one.
    summary = granclust.resume(out)
    o = cli("run", "--out", tmp / "whole", "--set", "particles.n=150", "--set", "container.radius=25",
            "--set", "run.warmup=5", "--set", "run.production=300000", "--set", "run.snapshot_interval=100")
    assert o.returncode == 0, o.stderr
    for name in ["timeseries.csv", "snapshots.bin", "final_state.bin"]:
        assert (out / name).read_bytes() == (tmp / "whole" / name).read_bytes(), name
    assert summary["collisions"] == json.loads((tmp / "whole" / "summary.json").read_text())["collisions"]
