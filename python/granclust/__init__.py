"""granclust from Python: scenes, native runs, run directories as numpy arrays, the
hydrostatic theory and marginal stability.

A thin layer over the Rust library (``granclust._native``): every result is the library's,
errors are subclasses of :class:`GranclustError`, one per kind (:class:`InputError`,
:class:`FileSystemError`, :class:`DamagedDataError`, :class:`EngineError`,
:class:`LammpsError` and :class:`LammpsNotFoundError`, :class:`InUseError`,
:class:`FailedError`), with the library's one-line messages; runs release the GIL, and Ctrl-C
stops a run through its checkpoint, raising :class:`RunInterrupted` (a ``KeyboardInterrupt``;
resume the run with :func:`resume`).

>>> import granclust
>>> scene = granclust.Scene.default().set("particles.n", 300).set("container.radius", 20)
>>> summary = granclust.run(scene.set("run.production", 800), out="run300")  # doctest: +SKIP
>>> rd = granclust.RunDir("run300")                                           # doctest: +SKIP
>>> rd.snapshots.shape                                                        # doctest: +SKIP
(161, 300, 4)
"""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _native
from ._native import (
    DamagedDataError,
    EngineError,
    FailedError,
    FileSystemError,
    GranclustError,
    InputError,
    InUseError,
    LammpsError,
    LammpsNotFoundError,
    RunInterrupted,
)

__all__ = [
    "DamagedDataError",
    "EngineError",
    "FailedError",
    "FileSystemError",
    "GranclustError",
    "InUseError",
    "InputError",
    "LammpsError",
    "LammpsNotFoundError",
    "RunDir",
    "RunInterrupted",
    "Scene",
    "k_max",
    "resume",
    "run",
    "stability",
    "theory",
]
__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]

#: Bytes of the snapshot file's header (magic, version, precision, N, d, container, run tag, size).
SNAPSHOT_HEADER_BYTES = 48


def _toml_value(value: Any) -> str:
    """A Python value as the right-hand side of ``--set key=value``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return str(value)


class Scene:
    """A scene: TOML text and ``key=value`` overrides, validated at every step (as ``--set``)."""

    def __init__(self, text: str, overrides: Optional[List[str]] = None) -> None:
        self.text = text
        self.overrides: List[str] = list(overrides or [])
        self._resolved: Dict[str, Any] = json.loads(_native.resolve_scene(self.text, self.overrides))

    @classmethod
    def default(cls) -> "Scene":
        """The embedded default scene (the study's N = 2761, R = 100, ε = 0.888)."""
        return cls(_native.default_scene_text())

    @classmethod
    def from_toml(cls, text: str) -> "Scene":
        """A scene from TOML text (keys missing from it take their defaults)."""
        return cls(text)

    @classmethod
    def from_file(cls, path: PathLike) -> "Scene":
        """A scene from a TOML file."""
        return cls(Path(path).read_text())

    def set(self, key: str, value: Any) -> "Scene":
        """A copy with ``key`` set to ``value`` (``scene.set("particles.n", 2761)``); a bad key or
        value raises :class:`GranclustError` with the CLI's message."""
        return Scene(self.text, self.overrides + [f"{key}={_toml_value(value)}"])

    def to_dict(self) -> Dict[str, Any]:
        """The resolved scene (every key, defaults filled in) as ``granclust scene check`` prints it."""
        out: Dict[str, Any] = json.loads(json.dumps(self._resolved))
        return out

    def __getitem__(self, key: str) -> Any:
        """A resolved value by its dotted key: ``scene["particles.n"]``."""
        node: Any = self._resolved
        for part in key.split("."):
            node = node[part]
        return node

    def __repr__(self) -> str:
        return f"Scene(overrides={self.overrides!r})"


def run(
    scene: Scene,
    out: PathLike,
    progress: bool = False,
    force: bool = False,
    analyze: bool = True,
    max_hours: Optional[float] = 2.0,
) -> Dict[str, Any]:
    """Runs ``scene`` with the native engine into ``out`` exactly as ``granclust run`` does (same
    seed, same bytes) and returns ``summary.json`` as a dict. A run the planner predicts to take
    longer than ``max_hours`` is refused before it starts (``None``: no limit). Ctrl-C writes a
    checkpoint and raises :class:`RunInterrupted` naming it; continue with :func:`resume`."""
    summary: Dict[str, Any] = json.loads(
        _native.run(scene.text, scene.overrides, os.fspath(out), progress, force, analyze, max_hours)
    )
    return summary


def resume(out: PathLike, progress: bool = False) -> Dict[str, Any]:
    """Continues the interrupted run in ``out`` (``granclust run --resume``); its summary."""
    summary: Dict[str, Any] = json.loads(_native.resume(os.fspath(out), progress))
    return summary


def _columns(rows: List[Dict[str, Any]]) -> Dict[str, np.ndarray]:
    """Rows of named numbers as one numpy array per column (None → nan)."""
    if not rows:
        return {}
    return {k: np.array([np.nan if r[k] is None else r[k] for r in rows], dtype=float) for k in rows[0]}


class RunDir:
    """A finished run directory (native or LAMMPS), checked as every reader checks it: a
    directory another process is writing, an interrupted run or files of another run are
    refused with :class:`GranclustError`."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        #: ``summary.json``.
        self.summary: Dict[str, Any] = json.loads(_native.open_run(os.fspath(self.path)))
        self._frames: Optional[np.ndarray] = None

    @property
    def series(self) -> np.ndarray:
        """``timeseries.csv`` as a numpy structured array (one field per column)."""
        return np.genfromtxt(self.path / "timeseries.csv", delimiter=",", names=True)

    def _snapshot_frames(self) -> np.ndarray:
        if self._frames is None:
            path = self.path / "snapshots.bin"
            with open(path, "rb") as f:
                head = f.read(SNAPSHOT_HEADER_BYTES)
            magic, _version, precision, n = struct.unpack_from("<8sIIQ", head)
            if magic != b"GRANSNAP":
                raise DamagedDataError(f"{path}: not a granclust snapshot file (bad magic)")
            dtype = np.dtype([("time", "<f8"), ("xv", f"<f{precision}", (n, 4))])
            frames = (path.stat().st_size - SNAPSHOT_HEADER_BYTES) // dtype.itemsize
            # Memory-mapped: a file of any size costs only the frames you touch.
            self._frames = np.memmap(path, dtype=dtype, mode="r", offset=SNAPSHOT_HEADER_BYTES, shape=(frames,))
        return self._frames

    @property
    def snapshots(self) -> np.ndarray:
        """Positions and velocities, shape (frames, N, 4): x, y, vx, vy in d and sqrt(T0/m),
        float32, memory-mapped from ``snapshots.bin``."""
        return self._snapshot_frames()["xv"]

    @property
    def times(self) -> np.ndarray:
        """The simulated time of each snapshot frame."""
        return np.array(self._snapshot_frames()["time"])

    def analysis(self, bins: Optional[int] = None) -> Dict[str, Any]:
        """The steady-state analysis (the keys of ``summary.json``'s ``analysis``), computed afresh
        with ``bins`` radial bins, writing nothing."""
        an: Dict[str, Any] = json.loads(self._analysed(bins)[0])
        return an

    def profile(self, bins: Optional[int] = None) -> Dict[str, np.ndarray]:
        """The radial profile: the columns of ``profile.csv`` as numpy arrays."""
        return _columns(json.loads(self._analysed(bins)[1]))

    def com_pdf(self, bins: Optional[int] = None) -> Dict[str, np.ndarray]:
        """The centre-of-mass PDF against its Gaussian: the columns of ``com_pdf.csv``."""
        return _columns(json.loads(self._analysed(bins)[2]))

    def hexatic(self, frame: int = -1, cutoff: Optional[float] = None) -> np.ndarray:
        """The local hexatic order ψ₆ of every disk at snapshot ``frame`` (complex, shape (N,)):
        ψ₆(j) = (1/n_j) Σ_k exp(6iθ_jk) over the disks closer than ``cutoff`` (default
        1.4 d, the rule of ``analysis.md``), 0 for a disk without neighbours; the same numbers
        as ``freud.order.Hexatic(k=6)`` on that neighbour list."""
        scene = self.summary["scene"]
        d = scene["particles"]["diameter"]
        periodic = scene["container"].get("side") if scene["container"]["kind"] == "periodic" else None
        x = np.ascontiguousarray(self.snapshots[frame][:, :2], dtype=np.float64).ravel().tolist()
        flat = np.array(_native.psi6(x, 1.4 * d if cutoff is None else cutoff, periodic))
        return flat[0::2] + 1j * flat[1::2]

    def export(self, format: str, out: Optional[PathLike] = None, frames: Optional[str] = None) -> Path:
        """``granclust export``: the snapshots as ``extxyz`` (ASE, OVITO), ``lammps-dump`` or
        ``gsd`` (gsd.hoomd, freud, OVITO), ``frames`` a Python slice as a string ("::10");
        written atomically into ``out`` (default: the CLI's name in the run directory)."""
        names = {"extxyz": "trajectory.extxyz", "lammps-dump": "trajectory.lammpstrj", "gsd": "trajectory.gsd"}
        path = Path(out) if out is not None else self.path / names.get(format, "trajectory")
        _native.export(os.fspath(self.path), os.fspath(path), format, frames)
        return path

    def to_gsd(self, out: Optional[PathLike] = None, frames: Optional[str] = None) -> Path:
        """The snapshots as GSD (HOOMD schema; see :meth:`export`): the path written."""
        return self.export("gsd", out, frames)

    def _analysed(self, bins: Optional[int]) -> Tuple[str, str, str]:
        if bins is None:
            return _native.analysis(os.fspath(self.path))
        return _native.analysis(os.fspath(self.path), bins)

    def __repr__(self) -> str:
        return f"RunDir({str(self.path)!r})"


def theory(
    scene: Optional[Scene] = None,
    relations: str = "both",
    lambda_: Optional[float] = None,
    f: Optional[float] = None,
    points: int = 400,
) -> Dict[str, Any]:
    """The hydrostatic profiles (``granclust theory``) for ``scene`` (default: the default scene)
    or the given Λ and f: ``{"report": {...}, "grossman": {"r_over_R", "n_over_nc",
    "T_over_T0"}, "enskog": {...}}`` with numpy arrays."""
    scene = scene or Scene.default()
    out = json.loads(_native.theory(scene.text, scene.overrides, relations, lambda_, f, points))
    result: Dict[str, Any] = {"report": out["report"]}
    for p in out["profiles"]:
        result[p["relation"]] = {k: np.asarray(v, dtype=float) for k, v in p.items() if k != "relation"}
    return result


def stability(lambda_: float, f: Any) -> np.ndarray:
    """The marginal-stability wave number k(f) at Λ (``granclust stability``), nan where the
    symmetric state has no marginal mode."""
    fs = np.atleast_1d(np.asarray(f, dtype=float))
    ks = _native.marginal_k(float(lambda_), [float(v) for v in fs])
    return np.array([np.nan if k is None else k for k in ks])


def k_max(lambda_: float, scan: int = 240) -> Optional[Tuple[float, float]]:
    """The largest marginal k over f at Λ and the f of it; None when stable for every k."""
    return _native.k_max(float(lambda_), scan)
