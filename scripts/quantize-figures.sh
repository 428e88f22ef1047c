#!/usr/bin/env bash
# The README's --quantize figures: bytes of the English oak plain and quantised, three.js parse
# times (tools/threejs-load, a fresh Node per run, the two files alternating; medians) and, when
# Blender is installed, its import times (scripts/blender-import.py; medians).
#
# Usage: scripts/quantize-figures.sh [OUT_DIR]   (default /tmp; RUNS=7 three.js runs, 3 Blender)
# Needs a release build (SYLVA=path/to/sylva, default target/release/sylva) and
# `npm ci --prefix tools/threejs-load`.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp}
runs=${RUNS:-7}
sylva=${SYLVA:-target/release/sylva}
plain=$out/oak.glb
quantized=$out/oak-quantized.glb

"$sylva" grow --preset presets/english_oak.ron --out "$plain" --json >"$out/oak.json"
"$sylva" grow --preset presets/english_oak.ron --out "$quantized" --quantize --json >"$out/oak-quantized.json"
for f in "$out/oak.json" "$out/oak-quantized.json"; do
    python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(d["out"], d["bytes"], "bytes, export", round(d["export_secs"], 2), "s", d.get("quantization", ""))' "$f"
done

median() { python3 -c 'import statistics, sys; print(round(statistics.median(float(x) for x in sys.argv[1:]), 1))' "$@"; }

declare -a parse_plain parse_quantized
for _ in $(seq "$runs"); do
    for f in "$plain" "$quantized"; do
        line=$(node tools/threejs-load/load.mjs "$f")
        ms=$(python3 -c 'import json, sys; d = json.loads(sys.argv[1]); print(d["parse_ms"] + d["all_levels_ms"])' "$line")
        if [[ $f == "$plain" ]]; then parse_plain+=("$ms"); else parse_quantized+=("$ms"); fi
    done
done
echo "three.js parse, every level (ms, median of $runs): plain $(median "${parse_plain[@]}"), quantised $(median "${parse_quantized[@]}")"
node tools/threejs-load/load.mjs "$plain" "$quantized" | python3 -c '
import json, sys
for line in sys.stdin:
    d = json.loads(line)
    print(d["file"], "triangles per node", [n["triangles"] for n in d["nodes"]], "warnings", d["warnings"])'

if command -v blender >/dev/null; then
    declare -a blender_plain blender_quantized
    for _ in 1 2 3; do
        for f in "$plain" "$quantized"; do
            line=$(blender -b --factory-startup --python scripts/blender-import.py -- "$f" 2>/dev/null | grep '^{')
            secs=$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["import_secs"])' "$line")
            if [[ $f == "$plain" ]]; then blender_plain+=("$secs"); else blender_quantized+=("$secs"); fi
        done
    done
    echo "Blender $(blender --version 2>/dev/null | head -1 | cut -d' ' -f2) import (s, median of 3): plain $(median "${blender_plain[@]}"), quantised $(median "${blender_quantized[@]}")"
fi
