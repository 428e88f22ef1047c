#!/usr/bin/env bash
# Exports one preset in each LOD layout (--lod-layout msft|nodes|files) and loads every file in
# real clients: the Khronos glTF validator, three.js's GLTFLoader under Node
# (tools/threejs-load), when `npm ci` has been run in tools/babylon-load Babylon.js's glTF
# loader in a NullEngine (tools/babylon-load/load.mjs) and, when `blender` is installed,
# Blender's own importer headless (scripts/blender-import.py, plain and --finest-only). Prints,
# per layout and file, the triangles each client shows (three.js: what gltf.scene draws;
# Babylon: the enabled meshes once loading completes, and streamed with range requests what it
# shows first; Blender: visible objects).
#
# Usage: scripts/check-lod-layouts.sh [PRESET] [OUT_DIR]
#   PRESET      default presets/silver_birch.ron
#   OUT_DIR     default ${TMPDIR:-/tmp}/sylva-lod-layouts (emptied first)
# Environment:
#   GROW_FLAGS  more flags for `sylva grow`, e.g. GROW_FLAGS='--impostor billboards'
#   SYLVA       the binary, default ./target/release/sylva
# Needs a release build (cargo build --release) and `npm ci` in tools/gltf-validate and
# tools/threejs-load; optional: `npm ci` in tools/babylon-load, and Blender
# (apt-get install -y blender python3-numpy).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-presets/silver_birch.ron}
out=${2:-${TMPDIR:-/tmp}/sylva-lod-layouts}
sylva=${SYLVA:-./target/release/sylva}
read -r -a grow_flags <<< "${GROW_FLAGS:-}"
[[ -x $sylva ]] || { echo "build first: cargo build --release" >&2; exit 2; }
rm -rf "$out" && mkdir -p "$out"
name=$(basename "$preset" .ron)
for layout in msft nodes files; do
    "$sylva" grow --preset "$preset" --lod-layout "$layout" --out "$out/$layout-$name.glb" --json "${grow_flags[@]}" > "$out/$layout.json"
done
mapfile -t files < <(find "$out" -name '*.glb' | sort)
node tools/gltf-validate/validate.mjs "${files[@]}" > "$out/validator.jsonl"
node tools/threejs-load/load.mjs "${files[@]}" > "$out/threejs.jsonl"
if [[ -d tools/babylon-load/node_modules ]]; then
    node tools/babylon-load/load.mjs "${files[@]}" > "$out/babylon.jsonl" 2>/dev/null || true
fi
if command -v blender >/dev/null; then
    blender -b --factory-startup --python scripts/blender-import.py -- "${files[@]}" 2>/dev/null | grep '^{' > "$out/blender.jsonl" || true
    blender -b --factory-startup --python scripts/blender-import.py -- --finest-only "${files[@]}" 2>/dev/null | grep '^{' > "$out/blender-finest.jsonl" || true
fi
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
def lines(name):
    path = os.path.join(out, name)
    if not os.path.exists(path):
        return {}
    rows = [json.loads(l) for l in open(path) if l.strip()]
    return {os.path.basename(r.get("file", r.get("uri", ""))): r for r in rows}
validator, three = lines("validator.jsonl"), lines("threejs.jsonl")
babylon = lines("babylon.jsonl")
blender, finest = lines("blender.jsonl"), lines("blender-finest.jsonl")
def babylon_shows(f):
    r = babylon.get(f)
    if r is None:
        return "–"
    return r.get("scene_triangles", r.get("error"))
def babylon_streamed(f):
    # What a streamed load (range requests) shows first, then each finer MSFT_lod level.
    r = babylon.get(f)
    if r is None:
        return "–"
    if "error" in r:
        return r["error"]
    s = r["streamed"]
    steps = [e["enabled_triangles"] for e in (s["msft_lod"] or {}).get("node_lods_loaded", [])]
    return " → ".join(map(str, steps)) if steps else s["ready"]["enabled_triangles"]
print(f"| file | levels in file | validator errors/warnings | three.js shows | "
      f"Babylon shows | Babylon streamed | Blender shows | Blender --finest-only |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for f in sorted(three):
    v = validator.get(f, {})
    t = three[f]
    levels = sum(1 for n in t.get("nodes", []) if n.get("triangles"))
    b = blender.get(f, {}).get("visible_triangles", "–")
    bf = finest.get(f, {}).get("visible_triangles", "–")
    print(f"| {f} | {levels} | {v.get('errors', '?')}/{v.get('warnings', '?')} | "
          f"{t.get('scene_triangles', t.get('error'))} | {babylon_shows(f)} | {babylon_streamed(f)} | "
          f"{b} | {bf} |")
loaded = [r for r in babylon.values() if "error" not in r]
if loaded:
    switching = [os.path.basename(r["file"]) for r in loaded if r["lod_switching"] or r["streamed"]["lod_switching"]]
    print()
    print(f"Babylon {loaded[0]['babylon']}: shows = enabled meshes once loading completes; "
          f"streamed = with useRangeRequests, triangles enabled after each MSFT_lod level arrives, "
          f"coarsest first. LOD switching (addLODLevel) set up in: {', '.join(switching) or 'none'}.")
PY
