#!/usr/bin/env bash
# Mutation testing of the source lines changed since a base revision (default: origin/main), with
# cargo-mutants (`cargo install cargo-mutants`; settings in .cargo/mutants.toml). Each mutant is
# built and tested in a copy of the tree; the tests run are those of the mutated file's package,
# without doctests. Exits non-zero if a mutant survives. Extra arguments go to cargo-mutants.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-origin/main}
shift || true
mkdir -p target
git diff "$base" -- 'crates/*/src/*.rs' 'crates/*/src/**/*.rs' > target/mutants.diff
if [ ! -s target/mutants.diff ]; then
    echo "no source lines changed since $base"
    exit 0
fi
cargo mutants --in-diff target/mutants.diff -j 1 "$@" -- --tests
