"""`granclust export` read by readers nobody here wrote: ASE (extended XYZ and the LAMMPS text
dump) and glotzerlab's gsd.hoomd (GSD). Frame count, times, positions, velocities and radii must
equal the run's snapshots: bit for bit from the text formats (shortest round-trip f32), and
from GSD within its f32 storage (the periodic box shifted to HOOMD's centred box). Run by
scripts/test.sh, which installs the readers and sets GRANCLUST_REQUIRE_READERS=1 so that a
missing reader fails instead of skipping."""

import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import granclust

BIN = os.environ.get("GRANCLUST_BIN", "granclust")
REQUIRED = os.environ.get("GRANCLUST_REQUIRE_READERS") == "1"


def reader(name):
    if REQUIRED:
        return __import__(name, fromlist=["_"])
    return pytest.importorskip(name)


@pytest.fixture(scope="module")
def runs():
    """A circle run and a periodic run with snapshots, in a temporary directory."""
    with tempfile.TemporaryDirectory(prefix="granclust-it-py-") as d:
        root = Path(d)
        common = ["--set", "run.warmup=5", "--set", "run.production=40", "--set", "run.snapshot_interval=4"]
        circle = ["--set", "particles.n=150", "--set", "container.radius=25", "--set", "particles.diameter=1.5"]
        (root / "periodic.toml").write_text(
            '[container]\nkind = "periodic"\nside = 30\n[particles]\nn = 300\n'
            "[collisions]\nrestitution = 1.0\n[run]\nproduction = 40\n")
        out = {}
        for name, scene, sets in [("circle", [], circle), ("periodic", [str(root / "periodic.toml")], [])]:
            o = subprocess.run([BIN, "run", *scene, "--no-analyze", "--out", str(root / name), *common, *sets],
                               capture_output=True, text=True)
            assert o.returncode == 0, o.stderr
            for fmt in ["extxyz", "lammps-dump", "gsd"]:
                o = subprocess.run([BIN, "export", str(root / name), "--format", fmt], capture_output=True, text=True)
                assert o.returncode == 0, o.stderr
            out[name] = granclust.RunDir(root / name)
        yield out


def geometry(rd):
    scene = rd.summary["scene"]
    periodic = scene["container"]["kind"] == "periodic"
    size = scene["container"]["side"] if periodic else scene["container"]["radius"]
    return periodic, size, scene["particles"]["diameter"]


@pytest.mark.parametrize("name", ["circle", "periodic"])
def test_ase_reads_the_extended_xyz(runs, name):
    ase_io = reader("ase.io")
    rd = runs[name]
    periodic, size, d = geometry(rd)
    frames = ase_io.read(rd.path / "trajectory.extxyz", index=":")
    snaps = np.asarray(rd.snapshots)
    assert len(frames) == len(snaps) > 5
    for atoms, want, t in zip(frames, snaps, rd.times):
        assert atoms.info["Time"] == t
        assert set(atoms.get_chemical_symbols()) == {"X"}
        pos = atoms.get_positions()
        assert np.array_equal(pos[:, :2].astype(np.float32), want[:, :2])
        assert np.all(pos[:, 2] == 0)
        # `velo` is OVITO's velocity column; ASE keeps it as an array of that name (ASE's own
        # velocities come from `momenta`, which needs masses).
        assert np.array_equal(atoms.arrays["velo"][:, :2].astype(np.float32), want[:, 2:])
        assert np.all(atoms.arrays["radius"] == d / 2)
        assert list(atoms.pbc) == ([True, True, False] if periodic else [False, False, False])
        side = size if periodic else 2 * size
        assert np.allclose(atoms.cell.lengths(), [side, side, d])


@pytest.mark.parametrize("name", ["circle", "periodic"])
def test_ase_reads_the_lammps_dump(runs, name):
    ase_io = reader("ase.io")
    rd = runs[name]
    frames = ase_io.read(rd.path / "trajectory.lammpstrj", index=":", format="lammps-dump-text")
    snaps = np.asarray(rd.snapshots)
    assert len(frames) == len(snaps)
    for atoms, want in zip(frames, snaps):
        # LAMMPS's lj units are ASE's Å (the positions) but not its velocity unit.
        pos = atoms.get_positions()
        assert np.array_equal(pos[:, :2].astype(np.float32), want[:, :2])
        # ASE converts LAMMPS lj velocities through its own unit system: compare directions
        # and ratios, which no unit changes.
        v = atoms.get_velocities()[:, :2]
        scale = np.linalg.norm(v) / np.linalg.norm(want[:, 2:])
        assert np.allclose(v / scale, want[:, 2:], rtol=1e-5, atol=1e-6)
    # (ASE keeps no radius column from a dump; tests/it/export.rs checks it in the text.)


@pytest.mark.parametrize("name", ["circle", "periodic"])
def test_gsd_hoomd_reads_the_gsd(runs, name):
    gsd_hoomd = reader("gsd.hoomd")
    rd = runs[name]
    periodic, size, d = geometry(rd)
    snaps = np.asarray(rd.snapshots)
    with gsd_hoomd.open(rd.path / "trajectory.gsd", "r") as traj:
        assert len(traj) == len(snaps)
        for k, (frame, want, t) in enumerate(zip(traj, snaps, rd.times)):
            assert frame.configuration.step == k
            assert frame.configuration.dimensions == 2
            side = size if periodic else 2 * size
            assert np.allclose(frame.configuration.box, [side, side, 0, 0, 0, 0])
            assert frame.particles.N == len(want)
            assert frame.particles.types == ["disk"]
            assert np.all(frame.particles.diameter == np.float32(d))
            shift = -0.5 * size if periodic else 0.0
            pos = frame.particles.position
            # f32 storage; the periodic shift by −L/2 rounds once more (half an f32 ulp of L).
            tol = 0 if not periodic else np.spacing(np.float32(size))
            assert np.all(np.abs(pos[:, :2] - (want[:, :2].astype(np.float64) + shift)) <= tol)
            assert np.all(pos[:, 2] == 0)
            assert np.array_equal(frame.particles.velocity[:, :2], want[:, 2:])
            assert frame.log["time"][0] == t


@pytest.mark.parametrize("name", ["circle", "periodic"])
def test_hexatic_order_is_freuds(runs, name):
    """ψ₆ of every disk equals freud.order.Hexatic(k=6) on the same neighbour rule (centres
    closer than 1.4 d), to freud's f32 round-off, on every tenth frame."""
    freud = reader("freud")
    rd = runs[name]
    periodic, size, d = geometry(rd)
    # freud's boxes are periodic: the circle goes into a box wide enough that no bond wraps.
    side = size if periodic else 2 * size + 4 * d
    box = freud.box.Box.square(side)
    hexatic = freud.order.Hexatic(k=6)
    for k in range(0, len(rd.times), 10):
        ours = rd.hexatic(k)
        pts = np.zeros((len(ours), 3))
        pts[:, :2] = rd.snapshots[k][:, :2]
        if periodic:
            pts[:, :2] -= size / 2
        hexatic.compute((box, pts), neighbors={"r_max": 1.4 * d, "exclude_ii": True})
        theirs = np.asarray(hexatic.particle_order)
        # freud leaves a disk without neighbours at 0 (or NaN in some versions): ours is 0.
        lonely = ~np.isfinite(theirs) | (theirs == 0)
        assert np.all(ours[lonely] == 0)
        # freud works in f32: each bond's angle carries up to 4 position roundings of
        # ε₃₂·|x| ≤ ε₃₂·L over a bond of at least ~d, and ψ₆ multiplies the angle by 6.
        tol = 6 * 4 * np.finfo(np.float32).eps * side / d
        assert np.allclose(ours[~lonely], theirs[~lonely], rtol=0, atol=tol)
        assert np.count_nonzero(~lonely) > len(ours) // 4
