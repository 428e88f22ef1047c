#!/usr/bin/env bash
# Regenerates docs/sketches/*.png: every preset grown with its own seed and drawn by
# `sylva grow --sketch` (front and side views). Run from anywhere: scripts/sketch-presets.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
for preset in presets/*.ron; do
    name=$(basename "$preset" .ron)
    ./target/release/sylva grow --preset "$preset" --sketch "docs/sketches/$name.png" --sketch-size 400
done
