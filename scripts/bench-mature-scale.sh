#!/usr/bin/env bash
# Growth speed and memory of every species preset grown on to N internodes (default 1,000,000),
# as `sylva bench --preset FILE --internodes N` measures it, one fresh process per preset, and the
# benchmark trees of both environments for reference. Prints a Markdown table.
#
#   scripts/bench-mature-scale.sh [--internodes N] [--runs R] [--presets "a b …"] [--json]
#
# A preset grown far past its age outgrows its shadow grid's voxel cap, which guards against a
# mistyped voxel size: the cap is raised for this run (the grid's untouched pages cost nothing).
set -euo pipefail
cd "$(dirname "$0")/.."
internodes=1000000
runs=1
presets=""
json=0
while [[ $# -gt 0 ]]; do
    case "$1" in
        --internodes) internodes="$2"; shift 2 ;;
        --runs) runs="$2"; shift 2 ;;
        --presets) presets="$2"; shift 2 ;;
        --json) json=1; shift ;;
        *) echo "bench-mature-scale: unknown argument $1 (expected --internodes N, --runs R, --presets LIST, --json)" >&2; exit 2 ;;
    esac
done
sylva="${CARGO_TARGET_DIR:-target}/release/sylva"
[[ -x "$sylva" ]] || cargo build --release --bin sylva
if [[ -z "$presets" ]]; then
    presets=$(ls presets/*.ron | xargs -n1 basename | sed 's/\.ron$//' | tr '\n' ' ')
fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for env in shadow space; do
    "$sylva" bench --env "$env" --internodes "$internodes" --runs "$runs" --json >> "$out"
done
for p in $presets; do
    [[ -f "presets/$p.ron" ]] || { echo "bench-mature-scale: no preset presets/$p.ron" >&2; exit 2; }
    "$sylva" bench --preset "presets/$p.ron" --internodes "$internodes" --runs "$runs" \
        --set environment.shadow.max_grid_voxels=1000000000 --json >> "$out" \
        || echo "{\"preset\": \"$p\", \"failed\": true}" >> "$out"
done
if [[ $json -eq 1 ]]; then
    cat "$out"
    exit 0
fi
echo "Measured $(date -u +%Y-%m-%d) on $(nproc) cores ($(lscpu | sed -n 's/^Model name: *//p' | head -1)), load average $(cut -d' ' -f1 /proc/loadavg) at the end;"
echo "\`scripts/bench-mature-scale.sh --internodes $internodes --runs $runs\` (median of $runs):"
echo
python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print("| preset | env | internodes | stopped | iterations | grow s | internodes/s | shed | grown/s | peak RSS MB | B/internode | environment MB |")
print("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for r in rows:
    if r.get("failed"):
        print(f"| {r['preset']} | – | failed | | | | | | | | | |")
        continue
    print(f"| {r['preset']} | {r['env']} | {r['internodes']:,} | {r.get('stopped', '')} | {r['iterations']} | {r['grow_secs']:.2f} | "
          f"{r['internodes_per_sec']/1e3:,.0f}k | {r['shed_internodes']:,} | {r['grown_per_sec']/1e3:,.0f}k | "
          f"{r['peak_rss_bytes']/1e6:,.0f} | {r['bytes_per_internode']:.0f} | {r['environment_bytes']/1e6:,.0f} |")
PY
