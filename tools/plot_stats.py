#!/usr/bin/env python3
"""Plots of one run's statistics (docs/stats.md): reads a stats.json that `grugsim run`,
`grugsim kernel` or `grugsim elf` wrote and draws, as PNG files in --out (default: a `plots`
folder beside the stats file):
  - every series (a line over its x unit; `rays.completed` is the paper's Fig. 7);
  - every breakdown (a bar per part, with its share of the total);
  - every histogram (its buckets, with count, mean, min and max, and the samples below and
    above the buckets), except those of numbered instances (each SIMT core, each GrUG
    pipeline: `bus.simt.core3.latency_cycles`), which get one figure per statistic with the
    mean and the largest sample of every instance;
  - the SIMT function profile, when the run has one: lane instructions of the --top functions
    (default 20), each labelled with its SIMT efficiency.
A statistic with nothing to draw in this run (a series without points, a histogram without
samples or a breakdown of zeros, as timing histograms in functional mode) is skipped and named,
not drawn empty. Prints the files it wrote. Needs matplotlib (tools/setup.sh installs it); under an interpreter
without it, the script runs itself again with the project's .venv/bin/python.

    tools/plot_stats.py STATS.json [--out DIR] [--top N]
"""
import argparse
import json
import os
import re
import sys

import plot_common


def file_name(kind, key):
    return f"{kind}_{re.sub(r'[^A-Za-z0-9_-]+', '_', key)}.png"


def title(key, stat):
    desc = stat.get("desc", "")
    return f"{key}\n{desc}" if desc else key


def save(plt, fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_series(plt, key, stat, path):
    points = stat.get("points") or []
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([p[0] for p in points], [p[1] for p in points], marker="." if len(points) < 60 else None)
    ax.set_xlabel(stat.get("x_unit", "x"))
    ax.set_ylabel(stat.get("unit", ""))
    ax.set_title(title(key, stat), fontsize=9)
    ax.grid(True, alpha=0.3)
    save(plt, fig, path)


def plot_breakdown(plt, key, stat, path):
    parts = stat.get("value") or {}
    names = list(parts)
    values = [parts[n] for n in names]
    total = sum(values)
    fig, ax = plt.subplots(figsize=(max(5, 0.7 * len(names) + 2), 4))
    bars = ax.bar(range(len(names)), values, color="tab:blue")
    for b, v in zip(bars, values):
        if total:
            ax.annotate(f"{100.0 * v / total:.1f}%", (b.get_x() + b.get_width() / 2, v),
                        ha="center", va="bottom", fontsize=7)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=30 if len(names) > 4 else 0, ha="right" if len(names) > 4
                       else "center", fontsize=8)
    ax.set_ylabel(stat.get("unit", ""))
    ax.set_title(title(key, stat) + f" (total {total:,})", fontsize=9)
    save(plt, fig, path)


def si(v):
    """1, 2, ..., 512, 1k, 2k, ..., 1M, ... for a log2 bucket's lower edge."""
    for div, suffix in ((1 << 30, "G"), (1 << 20, "M"), (1 << 10, "k")):
        if v >= div:
            return f"{v // div}{suffix}"
    return str(v)


def plot_histogram(plt, key, stat, path):
    buckets = stat.get("buckets") or []
    log2 = stat.get("scale") == "log2"
    # Up to the last non-empty bucket (the rest would only stretch the axis).
    last = max((i for i, c in enumerate(buckets) if c), default=-1)
    shown = buckets[:last + 1]
    fig, ax = plt.subplots(figsize=(7, 4))
    if shown:
        if log2:  # one bar per bucket, labelled with its lower edge: 0, 1, 2, 4, ...
            first = min(i for i, c in enumerate(shown) if c)
            shown = shown[first:]
            ax.bar(range(len(shown)), shown, width=0.9, color="tab:blue")
            ax.set_xticks(range(len(shown)))
            ax.set_xticklabels([si(0 if i == 0 else 1 << (i - 1))
                                for i in range(first, first + len(shown))],
                               rotation=45 if len(shown) > 12 else 0, fontsize=7)
        else:
            width = float(stat.get("bucket_width", 1))
            lower = float(stat.get("lower", 0))
            ax.bar([lower + i * width for i in range(len(shown))], shown, width=width,
                   align="edge", color="tab:blue")
        if max(shown) > 100 * max(1, min(c for c in shown if c)):
            ax.set_yscale("log")
    unit = stat.get("unit", "")
    ax.set_xlabel(f"{unit} (log2 buckets: each from the value shown to twice it)" if log2
                  else unit)
    ax.set_ylabel("samples")
    def num(name):
        v = stat.get(name)
        return v if isinstance(v, (int, float)) else 0

    summary = (f"count {num('count'):,}  mean {num('mean'):.4g}  min {num('min'):.4g}  "
               f"max {num('max'):.4g}")
    outside = [f"{n} {stat.get(n)}" for n in ("underflow", "overflow", "nan") if stat.get(n)]
    if outside:
        summary += "  (" + ", ".join(outside) + ")"
    ax.set_title(title(key, stat) + "\n" + summary, fontsize=8)
    save(plt, fig, path)


INSTANCE = re.compile(r"\.(core|pipeline)(\d+)\.")


def instance_families(stats):
    """{family key ("bus.simt.coreN.latency_cycles"): [(instance number, key), ...]} for the
    histograms of numbered instances (each SIMT core, each GrUG pipeline) with samples: drawn
    as one figure per family, not one per instance."""
    families = {}
    for key, stat in stats.items():
        m = INSTANCE.search(key)
        if m and stat.get("type") == "histogram" and has_samples("histogram", stat):
            family = key[:m.start()] + f".{m.group(1)}N." + key[m.end():]
            families.setdefault(family, []).append((int(m.group(2)), key))
    return {f: sorted(v) for f, v in families.items() if len(v) > 1}


def plot_instances(plt, family, members, stats, path):
    """Mean (bar) and largest sample (dot) of each instance's histogram."""
    numbers = [n for n, _ in members]
    means = [stats[k].get("mean") or 0 for _, k in members]
    maxima = [stats[k].get("max") or 0 for _, k in members]
    fig, ax = plt.subplots(figsize=(max(6, 0.25 * len(members) + 2), 4))
    ax.bar(numbers, means, color="tab:blue", label="mean")
    ax2 = ax.twinx()
    ax2.plot(numbers, maxima, "o", color="tab:red", markersize=3, label="max")
    kind = re.search(r"\.(core|pipeline)N\.", family).group(1)
    ax.set_xlabel(f"{kind} number")
    unit = stats[members[0][1]].get("unit", "")
    ax.set_ylabel(f"mean, {unit}")
    ax2.set_ylabel(f"max, {unit}", color="tab:red")
    desc = stats[members[0][1]].get("desc", "")
    ax.set_title(f"{family} ({len(members)} instances)\n{desc}", fontsize=8)
    save(plt, fig, path)


def function_profile(stats):
    """{function: (lane instructions, efficiency)} from simt.functions.<f>.* (or any prefix
    ending in .functions)."""
    prof = {}
    for key, stat in stats.items():
        m = re.match(r"^(.*\.functions)\.(.+)\.(lane_instructions|efficiency)$", key)
        if m:
            prof.setdefault((m.group(1), m.group(2)), {})[m.group(3)] = stat.get("value", 0)
    return prof


def plot_functions(plt, prof, top, path):
    rows = sorted(((v.get("lane_instructions", 0), f, v.get("efficiency", 0))
                   for (_, f), v in prof.items()), reverse=True)
    rows = [r for r in rows if r[0] > 0][:top]
    if not rows:
        return False
    rows.reverse()  # the largest at the top
    fig, ax = plt.subplots(figsize=(8, 0.32 * len(rows) + 1.5))
    bars = ax.barh(range(len(rows)), [r[0] for r in rows], color="tab:green")
    for b, r in zip(bars, rows):
        ax.annotate(f" eff {r[2]:.2f}", (b.get_width(), b.get_y() + b.get_height() / 2),
                    va="center", fontsize=7)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([r[1] for r in rows], fontsize=7)
    ax.set_xlabel("lane instructions")
    ax.set_title(f"SIMT function profile: the {len(rows)} functions with the most lane "
                 "instructions\n(eff: SIMT efficiency, active lanes per issued warp instruction "
                 "over the warp size)", fontsize=8)
    ax.margins(x=0.15)
    save(plt, fig, path)
    return True


def has_samples(kind, stat):
    """False for a series without points, a histogram without samples or a breakdown of zeros:
    nothing to draw (a mode that does not fill them), so no empty figure."""
    if kind == "series":
        return bool(stat.get("points"))
    if kind == "histogram":
        return bool(stat.get("count")) or any(stat.get("buckets") or [])
    if kind == "breakdown":
        value = stat.get("value")
        return isinstance(value, dict) and any(v for v in value.values())
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stats", help="a stats.json")
    ap.add_argument("--out", default="", help="folder of the PNG files")
    ap.add_argument("--top", type=int, default=20, help="functions in the SIMT profile")
    args = ap.parse_args()
    try:
        with open(args.stats) as f:
            stats = json.load(f)
    except OSError as e:
        sys.exit(f"plot_stats: {args.stats}: {e.strerror}")
    except ValueError as e:
        sys.exit(f"plot_stats: {args.stats}: not JSON: {e}")
    if not isinstance(stats, dict) or not stats or not all(
            isinstance(v, dict) and isinstance(v.get("type"), str) for v in stats.values()):
        sys.exit(f"plot_stats: {args.stats}: not a stats file (an object of statistics keyed by "
                 "name)")
    plt = plot_common.pyplot("plot_stats")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.stats)), "plots")
    os.makedirs(out, exist_ok=True)
    drawers = {"series": plot_series, "breakdown": plot_breakdown, "histogram": plot_histogram}
    written, empty = [], []
    families = instance_families(stats)
    grouped = {k for members in families.values() for _, k in members}
    for family in sorted(families):
        path = os.path.join(out, file_name("instances", family))
        plot_instances(plt, family, families[family], stats, path)
        written.append(path)
    for key in sorted(stats):
        stat = stats[key]
        kind = stat.get("type")
        if key in grouped:
            continue  # in its family's figure
        if kind in drawers and not has_samples(kind, stat):
            empty.append(key)  # e.g. latency histograms of a functional-mode run
        elif kind in drawers:
            path = os.path.join(out, file_name(kind, key))
            drawers[kind](plt, key, stat, path)
            written.append(path)
    prof = function_profile(stats)
    if prof:
        path = os.path.join(out, "simt_functions.png")
        if plot_functions(plt, prof, args.top, path):
            written.append(path)
    for path in written:
        print(f"wrote {path}")
    if empty:
        print(f"plot_stats: skipped {len(empty)} with no samples in this run: {', '.join(empty)}")
    if not written:
        print(f"plot_stats: {args.stats} has no series, breakdown, histogram or function "
              "profile to plot")
    return 0


if __name__ == "__main__":
    sys.exit(main())
