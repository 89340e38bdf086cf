#!/usr/bin/env python3
"""Quantum study (docs/timing.md, point 6): how far the SIMT cluster's quantum, or its
interleaving window, moves a timed frame from the reference, a quantum of one cycle (all
cores in lockstep, every request in time order). Runs `grugsim run --mode timed` with each
kernel at each value of `simt.quantum_cycles` (--vary quantum, the default) or of
`simt.interleave_cycles` at the default quantum (--vary interleave) and prints, against the
quantum-1 run of the same kernel: simulated cycles, the SIMT cores' mean load latency, the
GrUG unit's stall cycles (GrUG kernel), and the host time of the simulation (with its
speed-up). Every run must pass grugsim's own checks, and its image must equal the
reference's byte for byte (the quantum moves time, never a result); exit status 1 otherwise.
With --plot FILE it also draws the errors and host times against the value.

    tools/study_quantum.py [--build build/release] [--scene FILE] [--size 128]
                           [--kernels grug kdtree] [--vary quantum|interleave]
                           [--quanta 1 16 64 256 1024 4096]
                           [--set KEY=VALUE ...] [--out DIR] [--plot FILE]
                           [--workers N | --scheduler ADDRESS]

--quanta gives the values of the varied key. The runs are the points of a sweep
(tools/sweep.py, docs/sweep.md), one at a time by default (the host times are part of the
figures), resumable in --out.
"""
import argparse
import filecmp
import json
import os
import sys

import plot_common
import sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (stats key, label, printed format, the kernels it applies to) of the figures compared with
# the reference.
FIGURES = [
    ("sim.cycles", "cycles", "{:>11.0f}", ("grug", "kdtree")),
    ("simt.mem.mean_load_latency", "load latency", "{:>12.2f}", ("grug", "kdtree")),
    ("grug.stall_cycles", "GrUG stalls", "{:>11.0f}", ("grug",)),
]


# The key each --vary choice sweeps.
VARIED = {"quantum": "simt.quantum_cycles", "interleave": "simt.interleave_cycles"}


def val(stats, key):
    entry = stats.get(key)
    return entry.get("value") if entry else None


def run_all(args, kernels, quanta):
    """Every (kernel, quantum) run as one sweep (tools/sweep.py); returns
    {(kernel, quantum): (output folder, stats as stats.json has them, problem or None)}."""
    base = {"platform.mode": "timed", "run.width": args.size, "run.height": args.size}
    if args.scene:
        base["run.scene"] = args.scene
    for kv in args.set:
        key, sep, value = kv.partition("=")
        if not sep or not key:
            sys.exit(f"study_quantum: --set {kv}: expected KEY=VALUE")
        base[key] = value
    runs = [(k, q) for k in kernels for q in quanta]
    key = VARIED[args.vary]
    # The reference (value 1) is quantum 1 whatever is varied: every core in lockstep.
    spec = {"points": [{**base, "run.kernel": k, (key if q != 1 else VARIED["quantum"]): q}
                       for k, q in runs]}
    rows, _ = sweep.run_sweep(spec, "study_quantum", args.out, os.path.join(args.build, "grugsim"),
                              workers=args.workers, scheduler=args.scheduler,
                              log=lambda line: print(line, file=sys.stderr, flush=True))
    results = {}
    for run, row in zip(runs, rows):
        try:
            with open(os.path.join(row["out"], "stats.json")) as f:
                stats = json.load(f)
        except (OSError, ValueError):
            stats = {}
        problem = None
        if row["status"] != 0:
            lines = row["stderr_tail"].splitlines()
            problem = f"grugsim exited with {row['status']}" + (f": {lines[-1]}" if lines else "")
        results[run] = (row["out"], stats, problem)
    return results


def error(value, ref):
    if value is None or ref is None:
        return None
    return 100.0 * (value - ref) / ref if ref else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--scene", default="", help="glTF scene (default: the built-in one)")
    ap.add_argument("--size", type=int, default=128, help="image width and height")
    ap.add_argument("--kernels", nargs="+", default=["grug", "kdtree"],
                    choices=["grug", "kdtree"])
    ap.add_argument("--vary", choices=sorted(VARIED), default="quantum",
                    help="the key the values of --quanta set (default: quantum)")
    ap.add_argument("--quanta", nargs="+", type=int, default=[1, 16, 64, 256, 1024, 4096],
                    metavar="N", help="values of the varied key, in cycles")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a config key for every run (repeatable)")
    ap.add_argument("--out", default=os.path.join("out", "study_quantum"))
    ap.add_argument("--plot", default="", metavar="FILE", help="write a figure (PNG)")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=1,
                       help="local Dask workers (default 1: the host times are measured)")
    where.add_argument("--scheduler", help="a running Dask scheduler's address")
    args = ap.parse_args()
    sweep.require_dask()  # may run this script again under the venv: before any output
    if any(q < 1 for q in args.quanta):
        ap.error("--quanta: every value is at least 1 cycle")
    quanta = sorted(set(args.quanta) | {1})  # the reference is always run
    if args.plot:
        plot_common.require("study_quantum")  # before the runs

    runs = run_all(args, args.kernels, quanta)
    failed = False
    results = {}  # kernel -> [(quantum, figures dict, host seconds)]
    for kernel in args.kernels:
        print(f"{kernel} kernel, {args.size}x{args.size} rays, timed; errors against "
              f"simt.quantum_cycles=1")
        header = f"  {args.vary:>10}"
        for _, label, _, _ in FIGURES:
            header += f" {label:>12} {'error':>8}"
        print(header + f" {'host s':>7} {'speed-up':>8}")
        ref_out, ref_stats, problem = runs[(kernel, 1)]
        if problem:
            print(f"  quantum 1: {problem}")
            failed = True
            continue
        rows = []
        for q in quanta:
            out, stats, problem = runs[(kernel, q)]
            if problem:
                print(f"  {q:>10}: {problem}")
                failed = True
                continue
            same_image = filecmp.cmp(os.path.join(out, "image.png"),
                                     os.path.join(ref_out, "image.png"), shallow=False)
            # The reference row is quantum 1 whatever is varied.
            label = "q=1" if q == 1 and args.vary != "quantum" else str(q)
            line = f"  {label:>10}"
            figures = {}  # key -> error in %, None where it does not apply
            for key, _, fmt, kernels in FIGURES:
                v = val(stats, key) if kernel in kernels else None
                figures[key] = error(v, val(ref_stats, key))
                if figures[key] is None:
                    line += f" {'-':>12} {'':>8}"
                else:
                    line += " " + fmt.format(v).rjust(12) + f" {figures[key]:>+7.2f}%"
            host, ref_host = val(stats, "sim.host_seconds"), val(ref_stats, "sim.host_seconds")
            line += f" {host:>7.2f} {ref_host / host:>7.1f}x"
            if not same_image:
                line += "  IMAGE DIFFERS from the reference"
                failed = True
            print(line)
            rows.append((q, figures, host))
        results[kernel] = rows
        print()

    if args.plot and results:
        plot(args, results)
    return 1 if failed else 0


def plot(args, results):
    plt = plot_common.pyplot("study_quantum")
    fig, (ax_err, ax_time) = plt.subplots(1, 2, figsize=(11, 4.2))
    for kernel, rows in results.items():
        qs = [q for q, _, _ in rows]
        for key, label, _, _ in FIGURES:
            ys = [f[key] for _, f, _ in rows]
            if all(y is None for y in ys):
                continue
            ax_err.plot(qs, ys, marker="o", label=f"{kernel}: {label}")
        ax_time.plot(qs, [h for _, _, h in rows], marker="o", label=kernel)
    ax_err.axhline(0.0, color="grey", linewidth=0.8)
    ax_err.set_xscale("log", base=2)
    ax_err.set_xlabel(VARIED[args.vary])
    ax_err.set_ylabel("error against quantum 1 (%)")
    ax_err.set_title(f"Timing error of the {args.vary} window")
    ax_err.legend(fontsize=8)
    ax_time.set_xscale("log", base=2)
    ax_time.set_xlabel(VARIED[args.vary])
    ax_time.set_ylabel("host seconds of the simulation")
    ax_time.set_title("Host time")
    ax_time.legend(fontsize=8)
    fig.suptitle(f"{args.size}x{args.size} rays, timed"
                 + (f", {os.path.basename(args.scene)}" if args.scene else ""))
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"wrote {args.plot}")


if __name__ == "__main__":
    sys.exit(main())
