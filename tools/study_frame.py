#!/usr/bin/env python3
"""Frame study (docs/frame.md): `grugsim run` on every scene in scenes/ and, when present,
../shared/scenes/, with the kd-tree kernel and the GrUG kernel at grids 128, 256 and 512, at
512x512 by default. Prints per run the agreement with Embree, the match with the native
reference tracer, instructions per ray by group, down-traversal steps per ray, simulated
cycles and host time; then the bunny comparison with the paper (2.15x fewer traversal
instructions at grid 512, 32.5x fewer down-traversal steps). Exit status 1 when a run fails
its checks (below 99.99 % agreement, any reference mismatch, or a run that did not complete).
With --plot FILE it also draws, per scene, the lane instructions per ray of each run split by
firmware group (traversal, intersection, GrUG software, other) and its down-traversal steps per
ray (the paper's comparison of the kd-tree with GrUG at each grid).

The runs are the points of a sweep (tools/sweep.py, docs/sweep.md): on a local Dask cluster
(--workers, default one per core) or any Dask cluster (--scheduler), resumable in --out.

    tools/study_frame.py [--build build/release] [--size 512] [--mode functional]
                         [--scenes a.glb b.glb ...] [--grids 128 256 512] [--out DIR]
                         [--plot FILE] [--workers N | --scheduler ADDRESS]
"""
import argparse
import json
import os
import sys

import plot_common
import sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def scenes_default():
    found = []
    for folder in (os.path.join(ROOT, "scenes"), os.path.join(ROOT, "..", "shared", "scenes")):
        if os.path.isdir(folder):
            found += sorted(os.path.join(folder, f) for f in os.listdir(folder)
                            if f.endswith((".glb", ".gltf")))
    names, unique = set(), []
    for path in found:  # the repo's copy first; the shared folder adds the larger ones
        if os.path.basename(path) not in names:
            names.add(os.path.basename(path))
            unique.append(path)
    return unique


def run_name(scene, kernel, grid):
    return f"{os.path.splitext(os.path.basename(scene))[0]}_{kernel}{grid if kernel == 'grug' else ''}"


def run_all(args, scenes):
    """Every (scene, kernel, grid) run as one sweep; yields, in order, the run's name, scene,
    kernel, grid, exit status, stats (as stats.json has them) and a failed run's last stderr line."""
    runs = [(scene, kernel, grid) for scene in scenes
            for kernel, grid in [("kdtree", 512)] + [("grug", g) for g in args.grids]]
    spec = {"points": [{"run.scene": scene, "run.kernel": kernel, "run.grid": grid,
                        "run.width": args.size, "run.height": args.size,
                        "platform.mode": args.mode} for scene, kernel, grid in runs]}
    rows, _ = sweep.run_sweep(spec, "study_frame", args.out, os.path.join(args.build, "grugsim"),
                              workers=args.workers, scheduler=args.scheduler,
                              log=lambda line: print(line, file=sys.stderr, flush=True))
    for (scene, kernel, grid), row in zip(runs, rows):
        try:
            with open(os.path.join(row["out"], "stats.json")) as f:
                stats = json.load(f)
        except (OSError, ValueError):
            stats = {}
        code = row["status"] if isinstance(row["status"], int) else -1
        err = row["stderr_tail"].splitlines()[-1:] if code else []
        yield run_name(scene, kernel, grid), scene, kernel, grid, code, stats, err


def val(stats, key, default=0.0):
    entry = stats.get(key)
    return entry.get("value", default) if entry else default


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--mode", default="functional", choices=["functional", "timed"])
    ap.add_argument("--scenes", nargs="*", default=None)
    ap.add_argument("--grids", nargs="*", type=int, default=[128, 256, 512])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "study_frame"))
    ap.add_argument("--plot", default="", metavar="FILE", help="write a figure (PNG)")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=0, help="local Dask workers (default: one per core)")
    where.add_argument("--scheduler", help="a running Dask scheduler's address")
    args = ap.parse_args()
    sweep.require_dask()  # may run this script again under the venv: before any output
    scenes = args.scenes or scenes_default()
    if args.plot:
        plot_common.require("study_frame")  # before the runs
    os.makedirs(args.out, exist_ok=True)

    header = (f"{'run':<26} {'exit':>4} {'embree %':>9} {'ref %':>8} {'trav/ray':>9} "
              f"{'isect/ray':>9} {'grugsw/ray':>10} {'all/ray':>8} {'steps/ray':>9} "
              f"{'Mcycles':>8} {'sim s':>6}")
    print(header)
    print("-" * len(header))
    failed = 0
    results = {}
    for name, scene, kernel, grid, code, s, err in run_all(args, scenes):
        rays = max(val(s, "rays.total", 1), 1)
        lanes = (s.get("firmware.lane_instructions") or {}).get("value", {})
        agree, match = val(s, "embree.agree_fraction"), val(s, "reference.match_fraction")
        bad = code != 0 or agree < 0.9999 or match < 1.0
        failed += bad
        results[name] = {"stats": s, "rays": rays, "lanes": lanes, "scene": scene,
                         "label": "kd-tree" if kernel == "kdtree" else f"GrUG {grid}"}
        print(f"{name:<26} {code:>4} {100 * agree:>9.4f} {100 * match:>8.4f} "
              f"{lanes.get('traversal', 0) / rays:>9.1f} {lanes.get('intersection', 0) / rays:>9.1f} "
              f"{lanes.get('grug_software', 0) / rays:>10.1f} "
              f"{sum(lanes.values()) / rays:>8.1f} {val(s, 'traversal.down_steps') / rays:>9.2f} "
              f"{val(s, 'sim.cycles') / 1e6:>8.2f} {val(s, 'sim.host_seconds'):>6.1f}"
              + (f"  FAILED {' '.join(err)}" if bad else ""), flush=True)

    kd, gr = results.get("stanford_bunny_kdtree"), results.get("stanford_bunny_grug512")
    if kd and gr:
        def ratio(a, b):
            return a / b if b else float("inf")
        t_kd, t_gr = kd["lanes"].get("traversal", 0), gr["lanes"].get("traversal", 0)
        sw = gr["lanes"].get("grug_software", 0)
        steps_kd, steps_gr = val(kd["stats"], "traversal.down_steps"), val(gr["stats"], "traversal.down_steps")
        print("\nStanford bunny, GrUG grid 512 against the kd-tree (paper: 2.15x fewer traversal "
              "instructions, 32.5x fewer traversal steps)")
        print(f"  traversal instructions:             {ratio(t_kd, t_gr):6.2f}x fewer")
        print(f"  traversal + GrUG software part:     {ratio(t_kd, t_gr + sw):6.2f}x fewer")
        print(f"  down-traversal steps:               {ratio(steps_kd, steps_gr):6.2f}x fewer")
    print(f"\n{failed} run(s) failed their checks" if failed else "\nevery run passed its checks")
    if args.plot and results:
        plot(args, results)
    return 1 if failed else 0


GROUPS = [("traversal", "traversal"), ("intersection", "intersection"),
          ("grug_software", "GrUG software"), ("other", "other")]


def plot(args, results):
    plt = plot_common.pyplot("study_frame")
    scenes = []
    for r in results.values():
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    fig, axes = plt.subplots(2, len(scenes), figsize=(3.2 * len(scenes) + 1, 7), squeeze=False)
    for col, scene in enumerate(scenes):
        runs = [r for r in results.values() if r["scene"] == scene]
        labels = [r["label"] for r in runs]
        ax = axes[0][col]
        bottom = [0.0] * len(runs)
        for key, name in GROUPS:
            heights = [r["lanes"].get(key, 0) / r["rays"] for r in runs]
            ax.bar(labels, heights, bottom=bottom, label=name)
            bottom = [b + h for b, h in zip(bottom, heights)]
        ax.set_title(os.path.splitext(os.path.basename(scene))[0], fontsize=9)
        ax.tick_params(axis="x", labelrotation=45, labelsize=7)
        if col == 0:
            ax.set_ylabel("lane instructions per ray")
            ax.legend(fontsize=7)
        ax = axes[1][col]
        ax.bar(labels, [val(r["stats"], "traversal.down_steps") / r["rays"] for r in runs],
               color="tab:purple")
        ax.tick_params(axis="x", labelrotation=45, labelsize=7)
        if col == 0:
            ax.set_ylabel("down-traversal steps per ray")
    fig.suptitle(f"Frame study: {args.size}x{args.size} primary rays, {args.mode} mode")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)
    print(f"wrote {args.plot}")


if __name__ == "__main__":
    sys.exit(main())
