#!/usr/bin/env bash
# The whole test suite on a fresh Debian machine: installs what the tests need (LAMMPS, Open
# MPI, a single-node Slurm), runs every test in release mode (the physics tests simulate
# millions of collisions) with the LAMMPS and Slurm tests required, then checks that the
# tests left nothing behind: no file in the checkout, no temporary directory, no daemon this
# script started. Lints (fmt, clippy) are not run here, so a newer toolchain's new lints
# cannot fail a user's test run; CI runs them in .ci/run. Usage: scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v cc >/dev/null || need_apt+=(gcc)
# LAMMPS (Debian's `lammps`, binary `lmp`) for the harness tests against the real code.
command -v lmp >/dev/null || need_apt+=(lammps)
# Open MPI's launcher for the multi-rank tests (the lammps package normally brings it).
command -v mpirun >/dev/null || need_apt+=(openmpi-bin)
# Its Python module and numpy, for the exact hard thermal wall (fix python/invoke). LAMMPS
# embeds the system Python, so ask that one (a pyenv python3 on PATH would not see them).
sys_py=/usr/bin/python3
[ -x "$sys_py" ] || sys_py=python3
# mpi4py sums the exact wall's energy over MPI ranks.
"$sys_py" -c "import lammps, numpy, mpi4py" 2>/dev/null || need_apt+=(python3-lammps python3-numpy python3-mpi4py)
# venv and pip, for the Python module's tests (`pip install .` into a virtual environment).
"$sys_py" -c "import ensurepip, venv" 2>/dev/null || need_apt+=(python3-venv python3-pip)
if [ ${#need_apt[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
    else
        sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
    fi
fi
# ffmpeg and ffprobe for the movie tests (MP4 encoding, frame counts, decoded frames), without
# its recommended extras (about 90 packages instead of 110).
if ! command -v ffprobe >/dev/null; then
    sudo_=(); [ "$(id -u)" = 0 ] || sudo_=(sudo)
    "${sudo_[@]}" apt-get update -qq
    "${sudo_[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends ffmpeg
fi
if ! command -v cargo >/dev/null; then
    echo "scripts/test.sh: cargo not found; install Rust (https://rustup.rs or Debian's cargo)" >&2
    exit 2
fi

# A single-node Slurm on localhost for the sweep tests (installs slurmctld, slurmd, munge).
# Whatever slurm-up.sh starts is stopped again when this script ends, however it ends.
trap 'scripts/slurm-down.sh' EXIT
slurm_conf_line=$(scripts/slurm-up.sh | tail -n 1)
export "${slurm_conf_line?}"

# Leftovers are judged against this marker: anything newer in the checkout or the temporary
# directory was written by the tests.
tmp_root=${TMPDIR:-/tmp}
marker=$(mktemp "$tmp_root/granclust-test-marker.XXXXXX")
trap 'rm -f "$marker"; scripts/slurm-down.sh' EXIT

# With LAMMPS, Slurm and ffmpeg set up above, their tests must run, not skip. The whole
# workspace is resolved together, so the library built here is the one `pip install .` links
# below (python/Cargo.toml says how).
GRANCLUST_REQUIRE_LAMMPS=1 GRANCLUST_REQUIRE_SLURM=1 GRANCLUST_REQUIRE_FFMPEG=1 cargo test --release --workspace

# The Python module: `pip install .` (maturin, from PyPI) into a virtual environment under
# target/, then its pytest suite against the CLI just built. No bytecode, no pytest cache.
export PYTHONDONTWRITEBYTECODE=1
py_env=target/python-env
[ -x "$py_env/bin/python" ] || "$sys_py" -m venv "$py_env"
start=$SECONDS
# The readers the exports are tested by (ASE, gsd.hoomd), freud for the hexatic order, and
# mypy for the type stubs: the versions the tests were written against.
# nbclient, ipykernel and matplotlib execute examples/tour.ipynb end to end.
"$py_env/bin/pip" install --quiet --disable-pip-version-check . pytest ase==3.30.0 gsd==5.0.1 \
    freud-analysis==3.4.0 mypy==1.13.0 nbclient==0.10.2 nbformat==5.10.4 ipykernel==6.29.5 matplotlib==3.11.2
echo "scripts/test.sh: pip install took $((SECONDS - start)) s"
"$py_env/bin/python" -m mypy --strict --no-incremental --cache-dir=/dev/null python/granclust
GRANCLUST_BIN="$PWD/target/release/granclust" GRANCLUST_REQUIRE_READERS=1 GRANCLUST_REQUIRE_LAMMPS=1 "$py_env/bin/python" -m pytest -q \
    -p no:cacheprovider python/tests

left_in_checkout=$(find . \( -path ./target -o -path ./.git \) -prune -o -newer "$marker" -print | grep -v '^\.$' || true)
left_in_tmp=$(find "$tmp_root" -maxdepth 1 -name 'granclust-it-*' -newer "$marker" -print || true)
if [ -n "$left_in_checkout" ] || [ -n "$left_in_tmp" ]; then
    echo "scripts/test.sh: the tests left files behind:" >&2
    printf '%s\n' $left_in_checkout $left_in_tmp >&2
    exit 1
fi
echo "scripts/test.sh: all tests passed; nothing left in the checkout or in $tmp_root"
