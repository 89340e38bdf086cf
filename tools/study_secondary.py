#!/usr/bin/env python3
"""Secondary-ray study (docs/secondary.md): the paper's Fig. 6, 7 and 10 measures for shadow and
ambient-occlusion rays (docs/frame.md, "Secondary rays"), for each scene and structure, and what
the GrUG unit's hash-table cache does with them.

Every (scene, kernel, grid) runs four times through one sweep (tools/sweep.py, docs/sweep.md):
functional and timed, each with and without the secondary rays. The primary pass is the same
bit for bit in a run with and one without them (the second launch starts after it), so a
difference of the two is the second pass's own share of a frame-wide counter:
  - Fig. 6: lane instructions per secondary ray by firmware group, and down-traversal steps
    and GrUG iterations per ray of each kind (functional; secondary.* statistics);
  - Fig. 10: bytes read per secondary ray from each structure region (functional, the
    difference of memory.bytes_by_region);
  - Fig. 7: pixels whose secondary rays are done within the second pass's first --cycles
    kernel cycles, and the pass's cycles (timed; secondary.completed);
  - the hash-table cache: the second pass's requests and hit rate (timed, the difference of
    grug.cache.hits and grug.cache.misses) beside the primary pass's.
Writes OUT/secondary.csv, OUT/secondary.md (the tables) and, with matplotlib, OUT/fig6.png,
OUT/fig7.png and OUT/fig10.png. Exit status 1 when a run fails its checks (grugsim's own exit
status: incomplete, a reference mismatch, agreement with Embree below 99.99 %).

    tools/study_secondary.py [--build build/release] [--size 512] [--ao-rays 4]
                             [--scenes a.glb ...] [--kernels kdtree grug] [--grids 128 512]
                             [--cycles 300000] [--out DIR] [--workers N | --scheduler ADDRESS]
"""
import argparse
import csv
import json
import os
import sys

import plot_common
import sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GROUPS = ["traversal", "intersection", "grug_software", "other"]
KINDS = ["shadow", "ao"]


def val(stats, key, part=None):
    entry = stats.get(key) or {}
    v = entry.get("value", 0)
    if part is not None:
        return float(v.get(part, 0)) if isinstance(v, dict) else 0.0
    return float(v) if not isinstance(v, dict) else float(entry.get("total", 0))


def parts(stats, key):
    v = (stats.get(key) or {}).get("value", {})
    return v if isinstance(v, dict) else {}


def configs(args):
    out = []
    for kernel in args.kernels:
        if kernel.startswith("grug"):
            out += [(kernel, g) for g in args.grids]
        else:
            out.append((kernel, 512))
    return out


def label(kernel, grid):
    names = {"kdtree": "kd-tree", "grug": "GrUG"}
    return names.get(kernel, kernel) + (f" {grid}" if kernel.startswith("grug") else "")


def run_all(args):
    """Every run as one sweep; returns {(scene, kernel, grid, mode, secondary): (status, stats)}."""
    keys, points = [], []
    for scene in args.scenes:
        for kernel, grid in configs(args):
            for mode in ("functional", "timed"):
                for secondary in (False, True):
                    keys.append((scene, kernel, grid, mode, secondary))
                    points.append({"run.scene": scene, "run.kernel": kernel, "run.grid": grid,
                                   "run.width": args.size, "run.height": args.size,
                                   "platform.mode": mode, "run.shadows": secondary,
                                   "run.ao_rays": args.ao_rays if secondary else 0})
    rows, _ = sweep.run_sweep({"points": points}, "study_secondary", os.path.join(args.out, "runs"),
                              os.path.join(args.build, "grugsim"), workers=args.workers,
                              scheduler=args.scheduler,
                              log=lambda line: print(line, file=sys.stderr, flush=True))
    results = {}
    for key, row in zip(keys, rows):
        try:
            with open(os.path.join(row["out"], "stats.json")) as f:
                stats = json.load(f)
        except (OSError, ValueError):
            stats = {}
        status = row["status"] if isinstance(row["status"], int) else -1
        results[key] = (status, stats, row["stderr_tail"])
    return results


def completed_by(stats, key, cycles):
    done = 0.0
    for c, n in (stats.get(key) or {}).get("points", []):
        if c is not None and c <= cycles:
            done = max(done, n)
    return done


def measure(args, results):
    """One row per (scene, kernel, grid): the secondary rays' figures."""
    rows, failed = [], []
    for scene in args.scenes:
        for kernel, grid in configs(args):
            get = {(m, s): results[(scene, kernel, grid, m, s)]
                   for m in ("functional", "timed") for s in (False, True)}
            for (m, s), (status, _, tail) in get.items():
                if status != 0:
                    failed.append(f"{os.path.basename(scene)} {label(kernel, grid)} {m}"
                                  f"{' secondary' if s else ''}: exit {status}: "
                                  f"{(tail.splitlines() or [''])[-1]}")
            f_off, f_on = get[("functional", False)][1], get[("functional", True)][1]
            t_off, t_on = get[("timed", False)][1], get[("timed", True)][1]
            rays = {k: val(f_on, f"secondary.{k}.rays") for k in KINDS}
            total = sum(rays.values()) or 1.0
            row = {"scene": os.path.splitext(os.path.basename(scene))[0],
                   "structure": label(kernel, grid),
                   "primary rays hit": val(f_on, "rays.hit"),
                   "shadow rays": rays["shadow"], "ao rays": rays["ao"],
                   "shadow occluded": val(f_on, "secondary.shadow.occluded"),
                   "ao occluded": val(f_on, "secondary.ao.occluded")}
            lanes = parts(f_on, "secondary.lane_instructions")
            for g in GROUPS:
                row[f"{g} / ray"] = lanes.get(g, 0) / total
            row["instructions / ray"] = sum(lanes.values()) / total
            for k in KINDS:
                n = rays[k] or 1.0
                row[f"{k} down steps / ray"] = val(f_on, f"secondary.{k}.down_steps") / n
                row[f"{k} GrUG iterations / ray"] = val(f_on, f"secondary.{k}.grug_iterations") / n
                row[f"{k} tests / ray"] = val(f_on, f"secondary.{k}.intersection_tests") / n
            on_r, off_r = parts(f_on, "memory.bytes_by_region"), parts(f_off, "memory.bytes_by_region")
            for region in sorted(set(on_r) | set(off_r)):
                if region.startswith(("kd_", "grug_", "triangles", "bvh")):
                    row[f"bytes / ray {region}"] = (on_r.get(region, 0) - off_r.get(region, 0)) / total
            row["timed cycles, primary"] = val(t_off, "sim.cycles")
            row["timed cycles, second pass"] = val(t_on, "secondary.cycles")
            row[f"pixels done by {args.cycles} cycles"] = completed_by(t_on, "secondary.completed",
                                                                      args.cycles)
            hits = val(t_on, "grug.cache.hits") - val(t_off, "grug.cache.hits")
            misses = val(t_on, "grug.cache.misses") - val(t_off, "grug.cache.misses")
            row["GrUG requests, second pass"] = hits + misses
            row["GrUG cache hit rate, second pass"] = hits / (hits + misses) if hits + misses else 0
            p_h, p_m = val(t_off, "grug.cache.hits"), val(t_off, "grug.cache.misses")
            row["GrUG cache hit rate, primary"] = p_h / (p_h + p_m) if p_h + p_m else 0
            rows.append(row)
    return rows, failed


def number(v):
    if isinstance(v, float) and v.is_integer():
        return f"{int(v):,}"
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 10 else f"{v:,.0f}" if abs(v) >= 1000 else f"{v:.1f}"
    return str(v)


def write_tables(args, rows):
    columns = []
    for r in rows:
        columns += [c for c in r if c not in columns]
    with open(os.path.join(args.out, "secondary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    groups = [("Rays", ["primary rays hit", "shadow rays", "shadow occluded", "ao rays",
                        "ao occluded"]),
              ("Fig. 6: work per secondary ray (functional)",
               [c for c in columns if c.endswith("/ ray") and not c.startswith("bytes")]),
              ("Fig. 10: bytes read per secondary ray (functional)",
               [c for c in columns if c.startswith("bytes")]),
              ("Fig. 7 and the hash-table cache (timed)",
               [c for c in columns if c.startswith(("timed", "pixels", "GrUG requests", "GrUG cache"))])]
    lines = [f"# Secondary rays: {args.size}x{args.size}, a shadow ray and {args.ao_rays} AO rays "
             f"per hit\n"]
    for title, cols in groups:
        lines += [f"## {title}\n", "| scene | structure | " + " | ".join(cols) + " |",
                  "|---|---|" + "---|" * len(cols)]
        lines += ["| " + " | ".join([r["scene"], r["structure"]] +
                                    [number(r.get(c, 0)) for c in cols]) + " |" for r in rows]
        lines.append("")
    with open(os.path.join(args.out, "secondary.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


def plot(args, rows):
    plt = plot_common.pyplot("study_secondary")
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    figures = {
        "fig6.png": ("lane instructions per secondary ray", [(g, f"{g} / ray") for g in GROUPS]),
        "fig10.png": ("bytes read per secondary ray",
                      [(c[len("bytes / ray "):], c) for c in dict.fromkeys(
                          c for r in rows for c in r if c.startswith("bytes"))]),
        "fig7.png": (f"pixels done in the second pass's first {args.cycles} cycles",
                     [("pixels", f"pixels done by {args.cycles} cycles")]),
    }
    for name, (ylabel, series) in figures.items():
        fig, axes = plt.subplots(1, len(scenes), figsize=(3.4 * len(scenes) + 1, 4), squeeze=False)
        for col, scene in enumerate(scenes):
            runs = [r for r in rows if r["scene"] == scene]
            ax = axes[0][col]
            bottom = [0.0] * len(runs)
            for part, key in series:
                h = [r.get(key, 0) for r in runs]
                ax.bar([r["structure"] for r in runs], h, bottom=bottom, label=part)
                bottom = [b + x for b, x in zip(bottom, h)]
            ax.set_title(scene, fontsize=9)
            ax.tick_params(axis="x", labelrotation=45, labelsize=7)
            if col == 0:
                ax.set_ylabel(ylabel, fontsize=8)
                if len(series) > 1:
                    ax.legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, name), dpi=110)
        plt.close(fig)
        print(f"wrote {os.path.join(args.out, name)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--ao-rays", type=int, default=4)
    ap.add_argument("--scenes", nargs="*", default=[
        os.path.join(ROOT, "scenes", "stanford_bunny.glb"),
        os.path.join(ROOT, "scenes", "bart_kitchen.glb")])
    ap.add_argument("--kernels", nargs="*", default=["kdtree", "grug"])
    ap.add_argument("--grids", nargs="*", type=int, default=[128, 512])
    ap.add_argument("--cycles", type=int, default=300000,
                    help="Fig. 7: the second pass's first cycles (default: the paper's 300,000)")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "study_secondary"))
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=0, help="local Dask workers (default: one per core)")
    where.add_argument("--scheduler", help="a running Dask scheduler's address")
    args = ap.parse_args()
    sweep.require_dask()  # may run this script again under the venv: before any output
    os.makedirs(args.out, exist_ok=True)
    rows, failed = measure(args, run_all(args))
    write_tables(args, rows)
    try:
        plot(args, rows)
    except SystemExit as e:  # no matplotlib: the tables are written
        print(e, file=sys.stderr)
    for f in failed:
        print(f"FAILED {f}", file=sys.stderr)
    print(f"\n{len(failed)} run(s) failed their checks" if failed else "\nevery run passed its checks")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
