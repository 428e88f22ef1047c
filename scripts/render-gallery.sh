#!/usr/bin/env bash
# Regenerates docs/gallery/*.png: every species in presets/ rendered by `sylva render` with its own
# seed and the default camera and sky, mature and as a sapling, plus one sunset, one hazy sky,
# a close-up of the English oak's main fork and the mixed broadleaf stand (`render --scene`). Needs a Vulkan adapter (lavapipe is enough: apt-get install -y
# mesa-vulkan-drivers libvulkan1). Run from anywhere: scripts/render-gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
mkdir -p docs/gallery
size=(--width 640 --height 360)
for preset in presets/*.ron; do
    name=$(basename "$preset" .ron)
    ./target/release/sylva render --preset "$preset" --out "docs/gallery/$name.png" "${size[@]}"
    # The same individual as a sapling, a quarter of its age (at least 5 years), framed alike.
    age=$(grep -o 'iterations: [0-9]*' "$preset" | head -n 1 | grep -o '[0-9]*')
    sapling=$((age / 4 > 5 ? age / 4 : 5))
    ./target/release/sylva render --preset "$preset" --set "growth.iterations=$sapling" \
        --out "docs/gallery/${name}_sapling.png" "${size[@]}"
done
# Sunset: the sun 4° up in the west-south-west, the camera looking into it (backlit leaves).
./target/release/sylva render --preset presets/english_oak.ron --out docs/gallery/english_oak_sunset.png \
    "${size[@]}" --sun-elevation-deg 4 --sun-azimuth-deg 250 --camera-azimuth-deg 80 \
    --camera-elevation-deg 4 --turbidity 4
# Hazy: turbidity 9 at mid-morning.
./target/release/sylva render --preset presets/silver_birch.ron --out docs/gallery/silver_birch_hazy.png \
    "${size[@]}" --turbidity 9 --sun-elevation-deg 30 --sun-azimuth-deg 110
# The oak's main fork, full detail, from 8 m: laterals leave their parent's wall, no rope.
./target/release/sylva render --preset presets/english_oak.ron --out docs/gallery/english_oak_fork.png \
    --width 1280 --height 720 --full-detail --camera-target-height "${FORK_HEIGHT_M:-5.5}" \
    --camera-distance "${FORK_DISTANCE_M:-8}" --camera-elevation-deg 10
# The mixed broadleaf stand, grown together and drawn in one frame from the default raised camera.
./target/release/sylva render --scene scenes/mixed_broadleaf_stand.ron \
    --out docs/gallery/mixed_broadleaf_stand.png --width 1280 --height 720
