"""granclust from Python: scenes, native and LAMMPS runs, cross-checks, sweeps, plans and
coverage studies, run directories as numpy arrays, the hydrostatic theory and marginal
stability. Each call is the CLI's subcommand of the same name, run by the same library.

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
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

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
    "CrossCheck",
    "DamagedDataError",
    "EngineError",
    "FailedError",
    "FileSystemError",
    "GranclustError",
    "InUseError",
    "InputError",
    "LammpsError",
    "LammpsNotFoundError",
    "Plan",
    "RunDir",
    "RunInterrupted",
    "Scene",
    "Sweep",
    "Verdict",
    "coverage",
    "cross_check",
    "k_max",
    "lammps_run",
    "plan",
    "resume",
    "run",
    "stability",
    "sweep",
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


def _ns(n: Union[str, int, Sequence[int]]) -> str:
    """N values as the CLI's ``--n`` takes them: a list, one N, or "150,315" / "150:5055:165"."""
    if isinstance(n, str):
        return n
    if isinstance(n, int):
        return str(n)
    return ",".join(str(int(v)) for v in n)


def _paths(dirs: Optional[Sequence[PathLike]]) -> List[str]:
    return [os.fspath(d) for d in (dirs or [])]


def lammps_run(
    scene: Optional[Scene],
    out: PathLike,
    np: Optional[int] = None,
    lmp: Optional[PathLike] = None,
    time_limit: Optional[float] = None,
    force: bool = False,
    resume: bool = False,
    checkpoint_interval: Optional[float] = None,
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> Dict[str, Any]:
    """``granclust lammps-run``: ``scene`` through LAMMPS (the stiff Hookean deck, on ``np`` MPI
    ranks through ``mpirun`` above 1) into ``out``, analysed as the CLI analyses it; returns
    ``summary.json`` as a dict (a :class:`RunDir` opens the directory). With ``resume=True`` the
    interrupted run in ``out`` continues from its newest restart file (``scene=None``: the run's
    own). Raises :class:`LammpsNotFoundError` when ``lmp`` is missing, :class:`RunInterrupted`
    on Ctrl-C (a restart file is written)."""
    text = scene.text if scene is not None else None
    overrides = scene.overrides if scene is not None else []
    summary: Dict[str, Any] = json.loads(
        _native.lammps_run(
            text,
            overrides,
            os.fspath(out),
            None if lmp is None else os.fspath(lmp),
            np,
            time_limit,
            force,
            resume,
            checkpoint_interval,
            progress,
            max_hours,
        )
    )
    return summary


@dataclass(frozen=True)
class Verdict:
    """One scalar compared by a cross-check (a row of ``crosscheck.md``'s table)."""

    #: What was compared (``n_max_over_nc``, ``sigma_over_R``, ...).
    quantity: str
    #: The native engine's value and error.
    native: float
    native_error: float
    #: LAMMPS's value and error.
    lammps: float
    lammps_error: float
    #: native − LAMMPS, its combined error and the systematic difference the models allow.
    difference: float
    combined_error: float
    model_error: float
    #: ``"agree"``, ``"disagree"`` or ``"inconclusive"`` (an error bar is unreliable).
    outcome: str

    @property
    def agree(self) -> bool:
        """Not a disagreement (inconclusive counts as not disagreeing, as in ``crosscheck.json``)."""
        return self.outcome != "disagree"


class CrossCheck:
    """A finished cross-check: the verdicts as :class:`Verdict` objects, the radial profile's
    comparison bin by bin as numpy arrays (``crosscheck.csv``), and ``crosscheck.json`` as
    :attr:`report`."""

    def __init__(self, out: Path, report: Dict[str, Any], profile_rows: List[Dict[str, Any]]) -> None:
        #: The cross-check directory (native/, lammps/, crosscheck.md).
        self.out = out
        #: ``crosscheck.json``.
        self.report = report
        #: One verdict per scalar quantity.
        self.verdicts: List[Verdict] = [
            Verdict(
                quantity=v["quantity"],
                native=v["a"]["value"],
                native_error=v["a"]["error"],
                lammps=v["b"]["value"],
                lammps_error=v["b"]["error"],
                difference=v["difference"],
                combined_error=v["combined_error"],
                model_error=v["model_error"],
                outcome=v["outcome"],
            )
            for v in report["verdicts"]
        ]
        #: The profile comparison: r_mid_over_R, n_over_nc_native, n_over_nc_lammps, ... as
        #: arrays (nan where a side has no value), each bin's outcome as a list of strings.
        self.profile: Dict[str, Any] = _mixed_columns(profile_rows)

    @property
    def outcome(self) -> str:
        """``"agree"``, ``"disagree"`` or ``"inconclusive"``."""
        out: str = self.report["outcome"]
        return out

    @property
    def agree(self) -> bool:
        """No quantity and no profile bin disagrees (the CLI's exit code 0)."""
        return bool(self.report["agree"])

    def __getitem__(self, quantity: str) -> Verdict:
        """The verdict on one quantity: ``cc["sigma_over_R"]``."""
        for v in self.verdicts:
            if v.quantity == quantity:
                return v
        raise KeyError(quantity)

    def __repr__(self) -> str:
        return f"CrossCheck({str(self.out)!r}, outcome={self.outcome!r})"


def cross_check(
    scene: Optional[Scene],
    out: PathLike,
    seeds: int = 1,
    jobs: Optional[int] = None,
    native: Optional[Sequence[PathLike]] = None,
    lammps: Optional[Sequence[PathLike]] = None,
    engine: str = "native",
    z: float = 3.0,
    lmp: Optional[PathLike] = None,
    time_limit: Optional[float] = None,
    force: bool = False,
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> CrossCheck:
    """``granclust cross-check``: the native engine and LAMMPS on ``scene`` (``seeds`` seeds
    each; finished runs given as ``native=[dirs]`` / ``lammps=[dirs]`` are compared instead of
    run, and then ``scene`` must be None), judged against each other and the theory into
    ``out``. ``engine="auto"``: the native variant the planner picks. Without LAMMPS on PATH
    the native run is compared with the theory only (``report["lammps"]`` is False)."""
    given = scene is not None
    scene = scene or Scene.default()
    report, rows = _native.cross_check(
        scene.text,
        scene.overrides,
        given,
        os.fspath(out),
        None if lmp is None else os.fspath(lmp),
        time_limit,
        z,
        force,
        seeds,
        jobs,
        _paths(native),
        _paths(lammps),
        engine,
        progress,
        max_hours,
    )
    return CrossCheck(Path(out), json.loads(report), json.loads(rows))


class Sweep:
    """A local sweep's result: ``sweep.csv`` (:attr:`runs`) and ``sweep_by_n.csv``
    (:attr:`by_n`) as numpy columns, with the runs that failed."""

    def __init__(self, out: Path, result: Dict[str, Any]) -> None:
        #: The sweep directory (sweep.json, runs/, the tables).
        self.out = out
        rows: List[Dict[str, Any]] = result["rows"]
        #: One row per run: engine and status as lists of strings, the numbers as arrays.
        self.runs: Dict[str, Any] = _mixed_columns(rows)
        #: One row per (engine, N): the means over seeds and their errors.
        self.by_n: Dict[str, Any] = _mixed_columns(result["by_n"])
        #: The runs that failed, one line each.
        self.failures: List[str] = list(result["failures"])

    def __repr__(self) -> str:
        return f"Sweep({str(self.out)!r}, runs={len(self.runs.get('n', []))}, failures={len(self.failures)})"


def _mixed_columns(rows: List[Dict[str, Any]]) -> Dict[str, Any]:
    """Rows as columns: numbers (and None → nan) as float arrays, text as lists."""
    if not rows:
        return {}
    out: Dict[str, Any] = {}
    for k in rows[0]:
        values = [r[k] for r in rows]
        if all(v is None or isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            out[k] = np.array([np.nan if v is None else v for v in values], dtype=float)
        else:
            out[k] = values
    return out


def sweep(
    scene: Optional[Scene],
    n: Union[str, int, Sequence[int]],
    out: PathLike,
    seeds: int = 1,
    jobs: Optional[int] = None,
    engine: str = "native",
    target: Optional[str] = None,
    lmp: Optional[PathLike] = None,
    lmp_np: Optional[int] = None,
    force: bool = False,
    max_hours: Optional[float] = 2.0,
) -> Sweep:
    """``granclust sweep`` on this machine: every N of ``n`` (a list, or the CLI's
    ``"150,315"`` / ``"150:5055:165"``) × ``seeds`` seeds with ``engine`` (native, lammps, both,
    or auto: the planner's per N for ``target``) into ``out``, ``jobs`` at once. Finished runs
    are kept, interrupted ones continued; Ctrl-C raises :class:`RunInterrupted` after the
    running runs wrote checkpoints (call again to continue)."""
    scene = scene or Scene.default()
    result = json.loads(
        _native.sweep(
            scene.text,
            scene.overrides,
            "(python)",
            _ns(n),
            os.fspath(out),
            seeds,
            jobs,
            engine,
            target,
            None if lmp is None else os.fspath(lmp),
            lmp_np,
            force,
            max_hours,
        )
    )
    if result["interrupted"]:
        raise RunInterrupted(
            f"{os.fspath(out)}: sweep interrupted; the running runs wrote checkpoints. Call sweep() again to continue"
        )
    return Sweep(Path(out), result)


class Plan:
    """A plan: ``plan.json`` as :attr:`report`, ``plan.md`` as :attr:`markdown`, and every
    candidate as a row of :attr:`candidates` (numpy columns)."""

    def __init__(self, report: Dict[str, Any], markdown: str) -> None:
        #: ``plan.json``.
        self.report = report
        #: ``plan.md``: the table and the reasons.
        self.markdown = markdown
        rows = [dict(c, n=e["n"]) for e in report["entries"] for c in e["candidates"]]
        #: One row per (N, candidate): n, engine, ranks, tc, production, wall_clock_seconds,
        #: core_hours, model_error_relative, meets_target, chosen, ...
        self.candidates: Dict[str, Any] = _mixed_columns(
            [{k: v for k, v in r.items() if not isinstance(v, (list, dict))} for r in rows]
        )

    @property
    def chosen(self) -> List[Dict[str, Any]]:
        """The chosen candidate at each N."""
        return [c for e in self.report["entries"] for c in e["candidates"] if c["chosen"]]

    @property
    def total_core_hours(self) -> float:
        """The chosen runs' core-hours, summed."""
        return float(self.report["total_core_hours"])

    def __repr__(self) -> str:
        return f"Plan(N={[e['n'] for e in self.report['entries']]}, total_core_hours={self.total_core_hours:.3g})"


def plan(
    scene: Optional[Scene],
    n: Union[str, int, Sequence[int]],
    target: Optional[str] = None,
    cores: Optional[int] = None,
) -> Plan:
    """``granclust plan``: each engine's predicted cost to reach ``target`` (``"sigma:0.05"``,
    ``"nmax:0.01"``, ``"production:T"``; default the scene's production) at each N on ``cores``
    (default: this machine's), from the embedded calibration, and the choice. Writes nothing."""
    scene = scene or Scene.default()
    report, md = _native.plan(scene.text, scene.overrides, _ns(n), target, cores)
    return Plan(json.loads(report), md)


def coverage(
    scene: Optional[Scene],
    out: PathLike,
    seeds: int = 16,
    production: Optional[float] = None,
    warmup: Optional[float] = None,
    jobs: Optional[int] = None,
    force: bool = False,
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> Dict[str, Any]:
    """``granclust coverage``: ``seeds`` independent runs of ``scene`` into ``out`` and how often
    each estimate's own error bar covers the ensemble mean: the columns of ``coverage.csv``
    (``quantity`` and ``verdict`` as lists, the numbers as arrays)."""
    scene = scene or Scene.default()
    if production is not None:
        scene = scene.set("run.production", production)
    if warmup is not None:
        scene = scene.set("run.warmup", warmup)
    rows = json.loads(
        _native.coverage(scene.text, scene.overrides, os.fspath(out), seeds, jobs, force, progress, max_hours)
    )
    return _mixed_columns(rows)
