#!/usr/bin/env bash
# Every test, Rust and Python, on a fresh machine: lint, cargo test, the wheel in a venv, pytest,
# the stub check, the examples and the quick experiment. Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== rust: fmt, clippy, test"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace

echo "== python: venv, wheel, pytest"
python3 -m venv .venv
# shellcheck disable=SC1091
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q "maturin>=1.9.4,<2" numpy pytest mypy matplotlib
python -m pip install -q .
python -m pytest python/tests
python -m mypy.stubtest srnpb._srnpb

echo "== experiment: the paper's experiment, quick"
cargo run --release -- experiment --quick --quiet
