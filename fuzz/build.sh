#!/bin/sh
# Builds the AFL++ targets into $CARGO_TARGET_DIR (default /work/tgt-gate-fuzz).
set -e
cd "$(dirname "$0")"
export RUSTC_WRAPPER="$PWD/rustc-afl"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/work/tgt-gate-fuzz}"
exec cargo build --bins "$@"
