#!/usr/bin/env bash
# Side-by-side speed of EZ-Tree (Tree.generate() in Node) and Sylva (mesh + export of `sylva grow
# --out`), measured on this machine in one run, printed as a Markdown table (or JSON).
#
# Usage: scripts/eztree-compare.sh [options]
#   --runs N            Sylva runs per preset and variant, median taken (default 3)
#   --ez-runs N         EZ-Tree timed generate() calls per preset, median taken (default 15)
#   --ez-warmup N       EZ-Tree warm-up rounds over all presets before timing (default 5)
#   --presets LIST      Sylva presets, comma-separated file stems or paths
#                       (default: every presets/*.ron)
#   --ez-presets LIST   EZ-Tree presets, comma-separated names as in its TreePreset
#                       (default: all of them)
#   --no-quantize       Skip the `sylva grow --quantize` column
#   --scratch DIR       Where EZ-Tree is installed and the GLBs are written
#                       (default ${TMPDIR:-/tmp}/sylva-eztree; must be outside the repository)
#   --json              Print one JSON object instead of the Markdown report
#   -h, --help          This text
# Environment: SYLVA (the binary; default ${CARGO_TARGET_DIR:-target}/release/sylva, built with
# `cargo build --release` when missing), EZTREE_VERSION (default 1.1.0), THREE_VERSION
# (default 0.187.0).
#
# What is timed. EZ-Tree: Tree.generate() in one warm Node process: the branch skeleton, its tube
# and leaf geometry and three.js BufferGeometry/material objects, in memory (no file; textures are
# stubbed, Node has no DOM). Triangles are the index counts of the branch and leaf geometries.
# Sylva: a fresh `sylva grow --preset P --out FILE --json` per run; growth is excluded, the time is
# its mesh_secs (every level of detail meshed, plus the sanity check of every level) + export_secs
# (the glTF document built and written to a temporary file beside FILE, fsync'd, renamed over
# FILE). LOD0 triangles/s counts only the finest level against that whole time. Sylva warm: the
# same export timed in one process, `sylva bench --preset P --export FILE --runs N` (the median of
# N exports of one grown tree: allocations warm, as EZ-Tree's are), when this sylva has it.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "eztree-compare: $*" >&2; exit 1; }
log() { echo "eztree-compare: $*" >&2; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)
command_line="scripts/eztree-compare.sh$([[ $# -eq 0 ]] || printf ' %q' "$@")"
runs=3
ez_runs=15
ez_warmup=5
presets=""
ez_presets=""
quantize=1
scratch="${TMPDIR:-/tmp}/sylva-eztree"
json=0
eztree_version=${EZTREE_VERSION:-1.1.0}
three_version=${THREE_VERSION:-0.187.0}

while [[ $# -gt 0 ]]; do
    case $1 in
        --runs) runs=${2:?--runs needs a value}; shift 2 ;;
        --ez-runs) ez_runs=${2:?--ez-runs needs a value}; shift 2 ;;
        --ez-warmup) ez_warmup=${2:?--ez-warmup needs a value}; shift 2 ;;
        --presets) presets=${2:?--presets needs a value}; shift 2 ;;
        --ez-presets) ez_presets=${2:?--ez-presets needs a value}; shift 2 ;;
        --no-quantize) quantize=0; shift ;;
        --scratch) scratch=${2:?--scratch needs a value}; shift 2 ;;
        --json) json=1; shift ;;
        -h | --help) usage; exit 0 ;;
        *) die "unknown option $1 (see --help)" ;;
    esac
done
for n in "$runs" "$ez_runs" "$ez_warmup"; do
    [[ $n =~ ^[0-9]+$ ]] || die "run counts must be whole numbers, got '$n'"
done
[[ $runs -ge 1 && $ez_runs -ge 1 ]] || die "--runs and --ez-runs must be at least 1"

# --- tools -------------------------------------------------------------------------------------
command -v node >/dev/null || die "node is missing: install Node.js 18 or newer (it runs EZ-Tree)"
command -v npm >/dev/null || die "npm is missing: install it with Node.js (it installs EZ-Tree)"
command -v python3 >/dev/null || die "python3 is missing (it reads the JSON and prints the table)"
node_major=$(node -p 'process.versions.node.split(".")[0]')
[[ $node_major -ge 18 ]] || die "node $(node --version) is too old: EZ-Tree needs 18 or newer"

# --- scratch folder, outside the repository ---------------------------------------------------
mkdir -p "$scratch"
scratch=$(cd "$scratch" && pwd -P)
case "$scratch/" in
    "$repo/"*) die "--scratch $scratch is inside the repository $repo: choose a folder outside it" ;;
esac

# --- which Sylva presets ----------------------------------------------------------------------
declare -a preset_files=()
if [[ -z $presets ]]; then
    for f in "$repo"/presets/*.ron; do preset_files+=("$f"); done
else
    IFS=',' read -r -a wanted <<<"$presets"
    for p in "${wanted[@]}"; do
        p=${p// /}
        [[ -n $p ]] || continue
        if [[ -f $p ]]; then preset_files+=("$(cd "$(dirname "$p")" && pwd -P)/$(basename "$p")")
        elif [[ -f $repo/presets/$p.ron ]]; then preset_files+=("$repo/presets/$p.ron")
        elif [[ -f $repo/presets/$p ]]; then preset_files+=("$repo/presets/$p")
        else die "no preset '$p' (give a file, or a stem of presets/*.ron)"
        fi
    done
fi
[[ ${#preset_files[@]} -gt 0 ]] || die "no Sylva presets to run"

# --- EZ-Tree, installed (pinned) in the scratch folder ----------------------------------------
installed_version() {
    node -e 'try { console.log(require(process.argv[1]).version) } catch { console.log("") }' \
        "$scratch/node_modules/$1/package.json"
}
if [[ $(installed_version @dgreenheck/ez-tree) != "$eztree_version" || $(installed_version three) != "$three_version" ]]; then
    log "installing @dgreenheck/ez-tree@$eztree_version three@$three_version in $scratch"
    # A package.json of its own, so that npm installs here and not into a folder above.
    [[ -f $scratch/package.json ]] || echo '{ "name": "sylva-eztree-scratch", "private": true }' >"$scratch/package.json"
    (cd "$scratch" && npm install --no-audit --no-fund --loglevel=error \
        "@dgreenheck/ez-tree@$eztree_version" "three@$three_version" >&2) \
        || die "npm install failed (is the registry reachable?)"
fi
# ES modules resolve packages from the script's folder: run the bench from the scratch folder.
cp "$repo/scripts/eztree-bench.mjs" "$scratch/eztree-bench.mjs"

# --- Sylva binary -------------------------------------------------------------------------------
target_dir=${CARGO_TARGET_DIR:-$repo/target}
sylva=${SYLVA:-$target_dir/release/sylva}
if [[ ! -x $sylva ]]; then
    [[ -z ${SYLVA:-} ]] || die "SYLVA=$sylva is not an executable"
    command -v cargo >/dev/null || die "cargo is missing and $sylva is not built"
    log "building $sylva (cargo build --release)"
    (cd "$repo" && nice cargo build --release >&2)
    [[ -x $sylva ]] || die "cargo build --release did not produce $sylva"
fi
sylva_help=$("$sylva" grow --help)
if [[ $quantize == 1 ]] && ! grep -q -- '--quantize' <<<"$sylva_help"; then
    log "this sylva has no grow --quantize: that column is left out"
    quantize=0
fi

loadavg=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || true)

# --- EZ-Tree runs ---------------------------------------------------------------------------------
log "EZ-Tree: $ez_warmup warm-up rounds, then $ez_runs timed generate() per preset"
ez_args=(--runs "$ez_runs" --warmup "$ez_warmup")
[[ -z $ez_presets ]] || ez_args+=(--presets "$ez_presets")
(cd "$scratch" && node eztree-bench.mjs "${ez_args[@]}") >"$scratch/eztree.json" \
    || die "the EZ-Tree bench failed"

# --- Sylva runs -----------------------------------------------------------------------------------
variants=(plain)
[[ $quantize == 0 ]] || variants+=(quantize)
runs_file=$scratch/sylva-runs.jsonl
: >"$runs_file"
glb=$scratch/p.glb
for f in "${preset_files[@]}"; do
    name=$(basename "$f" .ron)
    for variant in "${variants[@]}"; do
        extra=()
        [[ $variant == plain ]] || extra=(--quantize)
        for r in $(seq "$runs"); do
            log "Sylva: $name ($variant) run $r/$runs"
            line=$("$sylva" grow --preset "$f" --out "$glb" --json "${extra[@]}") \
                || die "sylva grow --preset $f failed"
            python3 -c 'import json, sys
d = json.loads(sys.argv[1])
print(json.dumps({"preset": sys.argv[2], "variant": sys.argv[3], "report": d}))' \
                "$line" "$name" "$variant" >>"$runs_file"
        done
    done
done
# Warm: N exports in one process, as EZ-Tree's generate() calls run (median reported by bench).
if "$sylva" bench --help | grep -q -- '--export'; then
    for f in "${preset_files[@]}"; do
        name=$(basename "$f" .ron)
        log "Sylva: $name (warm, $runs exports in one process)"
        line=$("$sylva" bench --preset "$f" --export "$glb" --runs "$runs" --json) \
            || die "sylva bench --preset $f --export failed"
        python3 -c 'import json, sys
d = json.loads(sys.argv[1]); e = d["export"]
# As a grow report: the finest level, the rest, and the export split into mesh and the remainder.
r = {"triangles_per_lod": [e["finest_triangles"], e["triangles"] - e["finest_triangles"]],
     "mesh_secs": e["mesh_secs"], "export_secs": e["secs"] - e["mesh_secs"], "bytes": e["bytes"],
     "grow_secs": d["grow_secs"]}
print(json.dumps({"preset": sys.argv[2], "variant": "warm", "report": r}))' "$line" "$name" >>"$runs_file"
    done
else
    log "this sylva has no bench --export: the warm column is left out"
fi
rm -f "$glb"

# --- report ---------------------------------------------------------------------------------------
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -1)
commit=$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git -C "$repo" status --porcelain --untracked-files=no 2>/dev/null | head -1)
[[ -z $dirty ]] || commit="$commit + uncommitted changes"
export EZC_LOADAVG=$loadavg
export EZC_NPROC=$(nproc)
export EZC_CPU=${cpu:-unknown}
export EZC_DATE=$(date '+%Y-%m-%d %H:%M %Z')
export EZC_SYLVA_VERSION="$("$sylva" --version 2>/dev/null || echo sylva) (commit $commit)"
export EZC_NODE_VERSION=$(node --version)
export EZC_COMMAND=$command_line
python3 "$repo/scripts/eztree-compare.py" "$scratch/eztree.json" "$runs_file" \
    "$([[ $json == 1 ]] && echo json || echo markdown)"
