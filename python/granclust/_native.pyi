"""Type stubs for the compiled module under the granclust package (python/src/lib.rs)."""

from typing import List, Optional, Tuple

__version__: str

class GranclustError(Exception):
    """A granclust error: the library's one-line message."""

class InputError(GranclustError):
    """A scene key, an argument or a combination of them that cannot be run."""

class FileSystemError(GranclustError):
    """A file or directory that cannot be read or written."""

class DamagedDataError(GranclustError):
    """Data on disk that is damaged, incomplete or of another run."""

class EngineError(GranclustError):
    """The engine failed (inelastic collapse, a non-finite state, a violated invariant)."""

class LammpsError(GranclustError):
    """LAMMPS ran and failed."""

class LammpsNotFoundError(LammpsError):
    """LAMMPS is not installed, or the binary named does not run."""

class InUseError(GranclustError):
    """Another process holds the directory or is still writing it."""

class FailedError(GranclustError):
    """An outside tool (ffmpeg, sbatch) or a numerical solver failed."""

class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (or a stop request) ended a run after its checkpoint was written."""

def default_scene_text() -> str: ...
def resolve_scene(text: str, overrides: List[str]) -> str: ...
def run(
    text: str,
    overrides: List[str],
    out: str,
    progress: bool = False,
    force: bool = False,
    analyze: bool = True,
    max_hours: Optional[float] = 2.0,
) -> str: ...
def resume(out: str, progress: bool = False) -> str: ...
def open_run(dir: str) -> str: ...
def psi6(x: List[float], cutoff: float, periodic: Optional[float] = None) -> List[float]: ...
def export(dir: str, out: str, format: str, frames: Optional[str] = None) -> int: ...
def analysis(dir: str, bins: int = ...) -> Tuple[str, str, str]: ...
def read_frame(path: str, k: int) -> Tuple[float, List[float]]: ...
def theory(
    text: str,
    overrides: List[str],
    relations: str = "both",
    lambda_: Optional[float] = None,
    f: Optional[float] = None,
    points: int = 400,
) -> str: ...
def marginal_k(lambda_: float, f: List[float]) -> List[Optional[float]]: ...
def k_max(lambda_: float, scan: int = 240) -> Optional[Tuple[float, float]]: ...
def lammps_run(
    text: Optional[str],
    overrides: List[str],
    out: str,
    lmp: Optional[str] = None,
    np: Optional[int] = None,
    time_limit: Optional[float] = None,
    force: bool = False,
    resume: bool = False,
    checkpoint_interval: Optional[float] = None,
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> str: ...
def cross_check(
    text: str,
    overrides: List[str],
    scene_given: bool,
    out: str,
    lmp: Optional[str] = None,
    time_limit: Optional[float] = None,
    z: float = 3.0,
    force: bool = False,
    seeds: int = 1,
    jobs: Optional[int] = None,
    native: List[str] = ...,
    lammps: List[str] = ...,
    engine: str = "native",
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> Tuple[str, str]: ...
def sweep(
    text: str,
    overrides: List[str],
    origin: str,
    n: str,
    out: str,
    seeds: int = 1,
    jobs: Optional[int] = None,
    engine: str = "native",
    target: Optional[str] = None,
    lmp: Optional[str] = None,
    lmp_np: Optional[int] = None,
    force: bool = False,
    max_hours: Optional[float] = 2.0,
) -> str: ...
def plan(
    text: str, overrides: List[str], n: str, target: Optional[str] = None, cores: Optional[int] = None
) -> Tuple[str, str]: ...
def coverage(
    text: str,
    overrides: List[str],
    out: str,
    seeds: int = 16,
    jobs: Optional[int] = None,
    force: bool = False,
    progress: bool = False,
    max_hours: Optional[float] = 2.0,
) -> str: ...
