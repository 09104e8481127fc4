#!/usr/bin/env bash
# CI step: install Debian's Slurm and munge, build vbi, run the one-node
# Slurm test (ci/slurm-local.sh). Call from .ci/run after the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    apt-get update -qq
    apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
fi
# The project's virtual environment (the README's test command makes it)
# holds pyarrow; stock Debian refuses a global pip install.
if [ ! -x .venv/bin/python3 ]; then
    python3 -m venv .venv
fi
.venv/bin/python3 -c "import pyarrow" 2>/dev/null || .venv/bin/pip install --quiet -r tests/python/requirements.txt
export PATH="$PWD/.venv/bin:$PATH"
# The release binary: the README's commands build that profile already.
cargo build --release --bin vbi
bash ci/slurm-local.sh "${CARGO_TARGET_DIR:-target}/release/vbi" configs/sweeps/quarter-car-speeds.toml
