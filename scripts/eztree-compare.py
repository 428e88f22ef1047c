#!/usr/bin/env python3
"""The report of scripts/eztree-compare.sh: EZ-Tree's bench JSON and Sylva's `grow --json` runs,
as a Markdown report or one JSON object.

Usage: eztree-compare.py EZTREE_JSON SYLVA_RUNS_JSONL markdown|json
(machine and version strings come from EZC_* environment variables set by the shell script).
"""

import json
import os
import statistics
import sys


def load(ez_path, runs_path):
    with open(ez_path) as f:
        ez = json.load(f)
    groups = {}
    order = []
    with open(runs_path) as f:
        for line in f:
            if not line.strip():
                continue
            run = json.loads(line)
            key = (run["preset"], run["variant"])
            if key not in groups:
                groups[key] = []
                order.append(key)
            # The export fields are flattened into grow's report; accept them nested too.
            r = run["report"]
            groups[key].append(r.get("export", r))
    return ez, groups, order


def summarise_sylva(groups, order):
    rows = {}
    for preset, variant in order:
        reports = groups[(preset, variant)]
        tris = reports[0]["triangles_per_lod"]
        if any(r["triangles_per_lod"] != tris for r in reports):
            raise SystemExit(f"eztree-compare: {preset} ({variant}) gave different triangle counts across runs")
        totals = [r["mesh_secs"] + r["export_secs"] for r in reports]
        total = statistics.median(totals)
        best = min(totals)
        rows.setdefault(preset, {})[variant] = {
            "triangles_per_lod": tris,
            "lod0_triangles": tris[0],
            "all_levels_triangles": sum(tris),
            "bytes": reports[0]["bytes"],
            "runs": len(reports),
            "mesh_secs_median": statistics.median(r["mesh_secs"] for r in reports),
            "export_secs_median": statistics.median(r["export_secs"] for r in reports),
            # Growth is not part of the rate (EZ-Tree's generate() does grow its skeleton).
            "grow_secs_median": statistics.median(r["grow_secs"] for r in reports) if "grow_secs" in reports[0] else None,
            "mesh_plus_export_secs_median": total,
            "mesh_plus_export_secs_min": best,
            "lod0_triangles_per_sec": tris[0] / total,
            "all_levels_triangles_per_sec": sum(tris) / total,
        }
    return rows


def best_and_median(values):
    return {"best": max(values), "median": statistics.median(values)}


def build(ez, groups, order):
    sylva = summarise_sylva(groups, order)
    ez_rates = [p["triangles_per_sec"] for p in ez["presets"]]
    summary = {"ez_tree": best_and_median(ez_rates)}
    variants = []
    for rows in sylva.values():
        for v in rows:
            if v not in variants:
                variants.append(v)
    for v in variants:
        lod0 = [rows[v]["lod0_triangles_per_sec"] for rows in sylva.values() if v in rows]
        every = [rows[v]["all_levels_triangles_per_sec"] for rows in sylva.values() if v in rows]
        summary[f"sylva_{v}_lod0"] = best_and_median(lod0)
        summary[f"sylva_{v}_all_levels"] = best_and_median(every)
    ratios = {}
    for key, val in summary.items():
        if key == "ez_tree":
            continue
        ratios[key] = {
            "best_over_best": val["best"] / summary["ez_tree"]["best"],
            "median_over_median": val["median"] / summary["ez_tree"]["median"],
        }
    env = os.environ.get
    return {
        "machine": {
            "nproc": int(env("EZC_NPROC", "0")),
            "cpu": env("EZC_CPU", "unknown"),
            "loadavg_at_start": env("EZC_LOADAVG", ""),
        },
        "date": env("EZC_DATE", ""),
        "command": env("EZC_COMMAND", "scripts/eztree-compare.sh"),
        "versions": {
            "sylva": env("EZC_SYLVA_VERSION", ""),
            "ez_tree": ez.get("ez_tree_version"),
            "three": ez.get("three_version"),
            "node": ez.get("node_version"),
        },
        "ez_tree": ez,
        "sylva": sylva,
        "summary_triangles_per_sec": summary,
        "ratios": ratios,
    }


def mtri(x):
    return f"{x / 1e6:.2f} M"


def count(n):
    return f"{n:,}"


def markdown(doc):
    ez = doc["ez_tree"]
    v = doc["versions"]
    out = []
    m = doc["machine"]
    load = f", load average {m['loadavg_at_start']} at the start" if m["loadavg_at_start"] else ""
    out.append(f"Machine: {m['nproc']} cores ({m['cpu']}){load}, {doc['date']}.")
    out.append(
        f"Versions: {v['sylva']}; EZ-Tree {v['ez_tree']}, three {v['three']}, Node {v['node']}."
    )
    out.append(f"Command: `{doc['command']}`")
    out.append("")
    out.append(
        f"EZ-Tree, `Tree.generate()` in one warm Node process ({ez['warmup']} warm-up rounds over all "
        f"presets, then the median of {ez['runs']}; in memory, no file):"
    )
    out.append("")
    out.append("| EZ-Tree preset | triangles (branches + leaves) | generate() | triangles/s |")
    out.append("|---|---:|---:|---:|")
    for p in ez["presets"]:
        out.append(
            f"| {p['preset']} | {count(p['triangles'])} ({count(p['branch_triangles'])} + "
            f"{count(p['leaf_triangles'])}) | {p['generate_ms_median']:.1f} ms | {mtri(p['triangles_per_sec'])} |"
        )
    out.append("")
    sylva = doc["sylva"]
    has_q = any("quantize" in rows for rows in sylva.values())
    runs = next(iter(next(iter(sylva.values())).values()))["runs"]
    out.append(
        f"Sylva, a fresh `sylva grow --preset P --out FILE --json` per run, mesh_secs + export_secs "
        f"(every level meshed and checked, GLB written to a synced file; growth excluded, shown apart), "
        f"median of {runs} (the parts in brackets are their own medians):"
    )
    out.append("")
    head = "| Sylva preset | LOD0 triangles | all levels | grow (not timed) | mesh + export | LOD0 triangles/s | all levels triangles/s |"
    rule = "|---|---:|---:|---:|---:|---:|---:|"
    has_w = any("warm" in rows for rows in sylva.values())
    if has_w:
        head += " warm mesh + export | warm LOD0 triangles/s |"
        rule += "---:|---:|"
    if has_q:
        head += " `--quantize` mesh + export | `--quantize` LOD0 triangles/s |"
        rule += "---:|---:|"
    out.append(head)
    out.append(rule)
    for preset, rows in sylva.items():
        p = rows["plain"]
        grow = "–" if p["grow_secs_median"] is None else f"{p['grow_secs_median'] * 1e3:.0f} ms"
        line = (
            f"| {preset} | {count(p['lod0_triangles'])} | {count(p['all_levels_triangles'])} | {grow} | "
            f"{p['mesh_plus_export_secs_median'] * 1e3:.0f} ms ({p['mesh_secs_median'] * 1e3:.0f} + "
            f"{p['export_secs_median'] * 1e3:.0f}) | {mtri(p['lod0_triangles_per_sec'])} | "
            f"{mtri(p['all_levels_triangles_per_sec'])} |"
        )
        w = rows.get("warm")
        if w:
            line += f" {w['mesh_plus_export_secs_median'] * 1e3:.0f} ms | {mtri(w['lod0_triangles_per_sec'])} |"
        elif has_w:
            line += " – | – |"
        if has_q:
            q = rows.get("quantize")
            if q:
                line += (
                    f" {q['mesh_plus_export_secs_median'] * 1e3:.0f} ms | {mtri(q['lod0_triangles_per_sec'])} |"
                )
            else:
                line += " – | – |"
        out.append(line)
    out.append("")
    s = doc["summary_triangles_per_sec"]
    r = doc["ratios"]
    out.append("Triangles/s over the presets (best preset, median preset) and Sylva ÷ EZ-Tree:")
    out.append("")
    out.append("| | best | median | best ÷ EZ-Tree best | median ÷ EZ-Tree median |")
    out.append("|---|---:|---:|---:|---:|")
    out.append(f"| EZ-Tree generate() | {mtri(s['ez_tree']['best'])} | {mtri(s['ez_tree']['median'])} | – | – |")
    labels = {
        "sylva_plain_lod0": "Sylva LOD0",
        "sylva_plain_all_levels": "Sylva all levels",
        "sylva_quantize_lod0": "Sylva `--quantize` LOD0",
        "sylva_quantize_all_levels": "Sylva `--quantize` all levels",
        "sylva_warm_lod0": "Sylva LOD0, warm (`sylva bench --export`)",
        "sylva_warm_all_levels": "Sylva all levels, warm",
    }
    for key, label in labels.items():
        if key in s:
            out.append(
                f"| {label} | {mtri(s[key]['best'])} | {mtri(s[key]['median'])} | "
                f"{r[key]['best_over_best']:.1f}× | {r[key]['median_over_median']:.1f}× |"
            )
    return "\n".join(out)


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("markdown", "json"):
        raise SystemExit(__doc__)
    ez, groups, order = load(sys.argv[1], sys.argv[2])
    if not order:
        raise SystemExit("eztree-compare: no Sylva runs recorded")
    doc = build(ez, groups, order)
    if sys.argv[3] == "json":
        print(json.dumps(doc, indent=2))
    else:
        print(markdown(doc))


if __name__ == "__main__":
    main()
