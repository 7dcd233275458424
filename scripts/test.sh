#!/usr/bin/env bash
# Every test, Rust and Python, on a fresh machine: lint, cargo test, the wheel in a venv, pytest,
# the stub check and the examples (the quick experiment is a cli test), the docs (cargo doc, links,
# docs/results.md against the full experiment). Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage's start, so a slow CI run shows where its time went.
stage() { printf '== [%dm%02ds] %s\n' $((SECONDS / 60)) $((SECONDS % 60)) "$*"; }

stage "rust: fmt, clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
# The crate docs (the crate READMEs are their front pages): a broken intra-doc link or any other
# rustdoc warning fails. Their examples run as doctests in `cargo test --workspace` below.
stage "docs: cargo doc, links"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
# Every relative link and #anchor in every Markdown file of the repository resolves.
python3 scripts/check_links.py
stage "rust: test"
cargo test --workspace
# A short fuzz of the model loader, the CSV reader, the path spec parser and the bag reader
# (about two minutes, the bag reader 4 s of it;
# the long run's command and numbers are in docs/measurements.md). The test build, with its
# overflow checks, is the one `cargo test --workspace` just made; `cargo run --example` would
# rebuild every dependency for the root package's own feature set.
cargo build --workspace --examples
stage "rust: fuzz"
"${CARGO_TARGET_DIR:-target}/debug/examples/fuzz" --execs 20000
# docs/results.md is what the experiment prints: a release build of the command (a few minutes
# on 2 cores) and the full experiment (one to three minutes), compared with the committed file.
# After a change that moves the numbers, `python3 scripts/results_doc.py` regenerates it. The
# kernels give the same bits with AVX2+FMA and with AVX-512; a CPU without FMA may round the last
# bits differently (crates/srnpb-core/README.md), which a table could show.
stage "docs: docs/results.md against srnpb experiment"
results="$(mktemp -d)"
cargo run --release --quiet -- --quiet experiment --out "$results" >/dev/null
python3 scripts/results_doc.py --check --from "$results"
rm -rf "$results"

stage "python: venv and packages"
python3 -m venv .venv
# shellcheck disable=SC1091
. .venv/bin/activate
python -m pip install -q --upgrade pip
# mcap, mcap-ros2-support and rosbags: the independent ROS 2 bag implementations the bag tests
# and python/examples/bag.py check srnpb against (not dependencies of the wheel).
python -m pip install -q "maturin>=1.9.4,<2" numpy pytest mypy matplotlib scikit-learn pandas polars \
    mcap mcap-ros2-support rosbags
# Ray is a large wheel and has none for some platforms or Python versions; its test and example
# run wherever it installs, and the log says when it did not.
if ! python -m pip install -q "ray>=2.9"; then
    echo "warning: ray did not install here; the Ray sweep test and example are skipped"
fi
stage "python: wheel"
# The release wheel, exactly what users get from `pip install .`.
python -m pip install -q --force-reinstall --no-deps .
stage "python: pytest"
python -m pytest -q python/tests
stage "python: stubs, mypy, examples"
python -m mypy.stubtest srnpb._srnpb
python -m mypy  # the package, examples and tests, strict ([tool.mypy] in pyproject.toml)
out="$(mktemp -d)"
for example in paper streaming imitate sweep bag; do
    python python/examples/$example.py --quick --out "$out/$example"
done
if python -c "import ray" 2>/dev/null; then
    python python/examples/sweep.py --quick --backend ray --out "$out/sweep_ray"
fi
# The Python overhead bench runs and Python's results equal Rust's bit for bit (no timing at --quick).
python python/benchmarks/bench_overhead.py --quick
# The real-data examples read the development recordings beside the repository when they are there.
data=../shared/data
if [ -f "$data/unistroke_gestures.csv.gz" ] && [ -f "$data/pedestrians.csv.gz" ]; then
    python python/examples/gestures.py --data "$data/unistroke_gestures.csv.gz" --quick --out "$out/gestures"
    python python/examples/pedestrians.py --data "$data/pedestrians.csv.gz" --quick --out "$out/pedestrians"
else
    echo "warning: $data has no recordings; the gestures and pedestrians examples are skipped"
fi
echo "example figures in $out"
stage "done"
# The quick experiment (`srnpb experiment --quick`) runs in tests/cli.rs.
