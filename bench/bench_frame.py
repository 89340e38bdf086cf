#!/usr/bin/env python3
"""Frame speed (issue: a 512x512 Stanford-bunny frame with the GrUG kernel, the paper's
configuration, under 10 s of host time in functional mode and under 60 s in timed mode, on
one host core). Runs `grugsim run` with the defaults in both modes (and the kd-tree kernel
for comparison) and prints host seconds of the simulation, CPU seconds, simulated cycles,
SIMT lane instructions and lane instructions per host second.

    bench/bench_frame.py [--build build/release] [--size 512] [--kernels grug kdtree]
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--kernels", nargs="*", default=["grug", "kdtree"])
    ap.add_argument("--modes", nargs="*", default=["functional", "timed"])
    args = ap.parse_args()
    print(f"{'kernel':<8} {'mode':<11} {'host s':>7} {'cpu s':>7} {'Mcycles':>9} "
          f"{'M lane insns':>12} {'M lane insns/s':>14} {'match %':>8}")
    status = 0
    for kernel in args.kernels:
        for mode in args.modes:
            out = os.path.join(args.build, "bench_frame", f"{kernel}_{mode}")
            cmd = [os.path.join(args.build, "grugsim"), "run", "--kernel", kernel, "--mode", mode,
                   "--width", str(args.size), "--height", str(args.size), "--out", out]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode:
                print(f"{kernel:<8} {mode:<11} FAILED (exit {p.returncode}): {p.stderr.strip()[-300:]}")
                status = 1
                continue
            with open(os.path.join(out, "stats.json")) as f:
                s = json.load(f)
            v = lambda k: s[k]["value"]
            print(f"{kernel:<8} {mode:<11} {v('sim.host_seconds'):>7.2f} {v('sim.cpu_seconds'):>7.2f} "
                  f"{v('sim.cycles') / 1e6:>9.2f} {v('simt.lane_instructions') / 1e6:>12.1f} "
                  f"{v('sim.lane_instructions_per_second') / 1e6:>14.1f} "
                  f"{100 * v('reference.match_fraction'):>8.4f}", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
