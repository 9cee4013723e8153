#!/usr/bin/env bash
# The C ABI's call overhead from C++ over the Rust call (release build of the library).
# Usage: bash scripts/bench-capi.sh [built-in] [rate_hz] [calls_per_round] [rounds]
# (no arguments: paper-case2 and obstacle-pipe-filter at 1 kHz, 5001 rounds of 20 calls).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q -p aiauv-capi --release
mkdir -p target/capi-cpp
g++ -std=c++20 -O2 -I crates/aiauv-capi/include crates/aiauv-capi/benches/call_overhead.cpp \
    target/release/libaiauv_capi.a -lpthread -ldl -lm -o target/capi-cpp/call_overhead_release
if [ $# -gt 0 ]; then
    target/capi-cpp/call_overhead_release "$@"
else
    target/capi-cpp/call_overhead_release paper-case2
    target/capi-cpp/call_overhead_release obstacle-pipe-filter
fi
