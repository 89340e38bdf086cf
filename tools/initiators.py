#!/usr/bin/env python3
"""Per-initiator traffic of one run (docs/contention.md): reads a stats.json that `grugsim run`,
`kernel` or `elf` wrote and prints one row per initiator the memory saw (the host core, each
SIMT core, each GrUG pipeline, each traffic generator): requests, bytes read and written and
bandwidth in bytes per cycle at the memory, mean and largest latency (request to response, as
the bus saw it) and mean queueing at the memory modules and at the bus, in cycles (timed mode). --group sums the
initiators under a prefix (simt, grug, traffic) into one row each. --csv writes the rows.

    tools/initiators.py STATS.json [--group] [--csv FILE]
"""
import argparse
import csv
import json
import re
import sys

PREFIX = "memory.initiators."
COLUMNS = ("initiator", "requests", "bytes_read", "bytes_written", "bandwidth",
           "latency_mean", "latency_max", "queue_mean", "bus_queue_mean")


def initiators(stats):
    """Names of the initiators with a memory group, numbers in natural order (core2, core10)."""
    names = [k[len(PREFIX):-len(".requests")] for k in stats
             if k.startswith(PREFIX) and k.endswith(".requests")]
    return sorted(names, key=lambda n: [int(p) if p.isdigit() else p
                                        for p in re.split(r"(\d+)", n)])


def histogram(stats, key):
    h = stats.get(key)
    return (h["count"], h["sum"] or 0.0, h["max"] or 0.0) if h and h.get("count") else (0, 0.0, 0.0)


def row(stats, name):
    g = f"{PREFIX}{name}."
    n, lat_sum, lat_max = histogram(stats, f"bus.{name}.latency_cycles")
    qn, q_sum, _ = histogram(stats, g + "queue_cycles")
    bn, b_sum, _ = histogram(stats, f"bus.{name}.queue_cycles")
    return {
        "initiator": name,
        "requests": stats[g + "requests"]["value"],
        "bytes_read": stats[g + "bytes_read"]["value"],
        "bytes_written": stats[g + "bytes_written"]["value"],
        "bandwidth": stats[g + "bandwidth"]["value"] or 0.0,
        "latency_mean": lat_sum / n if n else None,
        "latency_max": lat_max if n else None,
        "queue_mean": q_sum / qn if qn else None,
        "bus_queue_mean": b_sum / bn if bn else None,
        "_weights": (n, lat_sum, qn, q_sum, bn, b_sum),
    }


def grouped(rows):
    """One row per first name part (simt.core3 -> simt): sums, and means weighted by samples."""
    out = {}
    for r in rows:
        key = r["initiator"].split(".")[0]
        g = out.setdefault(key, {"initiator": key, "requests": 0, "bytes_read": 0,
                                 "bytes_written": 0, "bandwidth": 0.0, "latency_max": None,
                                 "_w": [0, 0.0, 0, 0.0, 0, 0.0]})
        for c in ("requests", "bytes_read", "bytes_written", "bandwidth"):
            g[c] += r[c]
        if r["latency_max"] is not None:
            g["latency_max"] = max(g["latency_max"] or 0.0, r["latency_max"])
        g["_w"] = [a + b for a, b in zip(g["_w"], r["_weights"])]
    for g in out.values():
        n, lat, qn, q, bn, b = g.pop("_w")
        g["latency_mean"] = lat / n if n else None
        g["queue_mean"] = q / qn if qn else None
        g["bus_queue_mean"] = b / bn if bn else None
    return list(out.values())


def text(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 100 else f"{v:.1f}"
    return str(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("stats")
    ap.add_argument("--group", action="store_true", help="one row per initiator prefix")
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    args = ap.parse_args()
    try:
        with open(args.stats, encoding="utf-8") as f:
            stats = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"initiators: cannot read {args.stats}: {e}")
    names = initiators(stats)
    if not names:
        sys.exit(f"initiators: {args.stats} has no {PREFIX}* statistics (a run of this version?)")
    rows = [row(stats, n) for n in names]
    if args.group:
        rows = grouped(rows)
    table = [[text(r[c]) for c in COLUMNS] for r in rows]
    widths = [max(len(c), *(len(t[i]) for t in table)) for i, c in enumerate(COLUMNS)]
    print("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(COLUMNS, widths))))
    for t in table:
        print("  ".join(v.ljust(w) if i == 0 else v.rjust(w) for i, (v, w) in enumerate(zip(t, widths))))
    if args.csv:
        with open(args.csv, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for r in rows:
                w.writerow(["" if r[c] is None else r[c] for c in COLUMNS])
        print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
