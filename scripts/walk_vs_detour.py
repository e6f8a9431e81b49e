"""The table of scripts/walk-vs-detour.sh: python3 scripts/walk_vs_detour.py OUT."""

import json
import sys
from pathlib import Path


def quantile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * (len(values) - 1)))] if values else float("nan")


def rows_of(path):
    return [line.split(",") for line in path.read_text().splitlines() if line and not line.startswith("#")]


out = Path(sys.argv[1])
print("| | " + " | ".join(["dungeon", "nav_test", "undulating"]) + " |")
print("|---|---|---|---|")
table = {}
for mesh in ["dungeon", "nav_test", "undulating"]:
    ours = json.loads((out / f"ours_{mesh}.json").read_text())
    answers = ours["results"]
    detour_rows = rows_of(out / f"detour_{mesh}.csv")
    peer = [json.loads(line) for line in (out / f"detour_{mesh}.jsonl").read_text().splitlines() if line.strip()]
    peer = next(p for p in peer if "query_median_us" in p)
    complete = [(a, d) for a, d in zip(answers, detour_rows) if d[6] == "complete"]
    found = [(a, d) for a, d in complete if a["status"] == "found"]
    partial = [(a, d) for a, d in zip(answers, detour_rows) if d[6] == "partial"]
    ratios = [a["length"] / float(d[7]) for a, d in found if float(d[7]) > 0]
    times = [a["plan_ms"] * 1e3 for a in answers]
    on_mesh = [a for a in answers if a.get("navmesh")]
    mesh_times = [a["plan_ms"] * 1e3 for a in on_mesh]
    setup = ours["setup"]
    p50, p95 = quantile(times, 0.5), quantile(times, 0.95)
    d50, d95 = peer["query_median_us"], peer["query_p95_us"]
    table[mesh] = {
        "answered by a mesh (found / partial)": f"{len(on_mesh):,} ({sum(a['status'] == 'found' for a in on_mesh):,} / {sum(a['status'] == 'partial' for a in on_mesh):,})",
        "all rows' plan_ms p50 / p95": f"{p50:.1f} / {p95:.1f} us",
        "mesh answers' plan_ms p50 / p95": f"{quantile(mesh_times, 0.5):.1f} / {quantile(mesh_times, 0.95):.1f} us",
        "Detour's query p50 / p95 (same run)": f"{d50:.2f} / {d95:.2f} us",
        "ours over Detour, p50 / p95": f"{p50 / d50:.1f}x / {p95 / d95:.1f}x",
        "Detour-complete rows found": f"{len(found):,} of {len(complete):,}",
        "Detour-partial rows found": f"{sum(a['status'] == 'found' for a, _ in partial):,} of {len(partial):,}" if partial else "none partial",
        "length / Detour's p50 / p95": f"{quantile(ratios, 0.5):.4f} / {quantile(ratios, 0.95):.4f}",
        "setup: meshes": f"{setup.get('navmesh_ms', 0):.0f} ms, {setup.get('navmesh_polygons', 0):,} polygons, {setup.get('navmesh_bytes', 0) / 1e3:.0f} KB (Detour {peer.get('navmesh_bytes', 0) / 1e3:.0f} KB)",
    }
for key in table["dungeon"]:
    print(f"| {key} | " + " | ".join(table[m][key] for m in ["dungeon", "nav_test", "undulating"]) + " |")
