#!/usr/bin/env bash
# The whole test suite on a fresh Debian machine: installs what the tests need, checks
# formatting and lints, then runs every test in release mode (the physics tests simulate
# millions of collisions). Usage: scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v cc >/dev/null || need_apt+=(gcc)
# LAMMPS (Debian's `lammps`, binary `lmp`) for the harness tests against the real code.
command -v lmp >/dev/null || need_apt+=(lammps)
# Its Python module and numpy, for the exact hard thermal wall (fix python/invoke). LAMMPS
# embeds the system Python, so ask that one (a pyenv python3 on PATH would not see them).
sys_py=/usr/bin/python3
[ -x "$sys_py" ] || sys_py=python3
"$sys_py" -c "import lammps, numpy" 2>/dev/null || need_apt+=(python3-lammps python3-numpy)
if [ ${#need_apt[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
    else
        sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
    fi
fi
if ! command -v cargo >/dev/null; then
    echo "scripts/test.sh: cargo not found; install Rust (https://rustup.rs or Debian's cargo)" >&2
    exit 2
fi
rustup component list --installed 2>/dev/null | grep -q rustfmt || rustup component add rustfmt clippy 2>/dev/null || true

# A single-node Slurm on localhost for the sweep tests (installs slurmctld, slurmd, munge).
slurm_conf_line=$(scripts/slurm-up.sh | tail -n 1)
export "${slurm_conf_line?}"

cargo fmt --check
cargo clippy --release --all-targets -- -D warnings
# With LAMMPS and Slurm set up above, their tests must run, not skip.
GRANCLUST_REQUIRE_LAMMPS=1 GRANCLUST_REQUIRE_SLURM=1 cargo test --release
