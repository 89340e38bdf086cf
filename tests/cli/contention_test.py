"""contention_test.py GRUGSIM WORKDIR: the contention experimenter's features end to end.

A timed GrUG frame with DRAM timing and two traffic generators (a random reader and a strided
writer) must still match its native reference and Embree, and its statistics must add up:
every SIMT core, GrUG pipeline, the host and each generator is its own initiator in the bus and
the memory, their requests sum to the totals, every DRAM access is a row hit, miss or conflict,
no latency or queueing histogram overflows, and the same run twice gives the same statistics.
tools/initiators.py prints one row per initiator group, tools/plot_stats.py one figure per
per-core statistic. A generator that writes into the scene
is an error naming both, before any ray."""
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "scenes", "cornell_box.glb")
TRAFFIC = ["--set", "traffic.generators=noise,dma",
           "--set", "traffic.noise.pattern=random", "--set", "traffic.noise.interval_cycles=8",
           "--set", "traffic.dma.pattern=strided", "--set", "traffic.dma.stride_bytes=8192",
           "--set", "traffic.dma.read_fraction=0", "--set", "traffic.dma.outstanding=2",
           "--set", "traffic.dma.request_bytes=128", "--set", "traffic.dma.base=0xf0000000",
           "--set", "memory.timing=dram"]


def fail(message):
    print(f"contention_test: FAILED: {message}")
    sys.exit(1)


def run(grugsim, out, extra, expect=0):
    p = subprocess.run([grugsim, "run", "--scene", SCENE, "--width", "32", "--height", "32",
                        "--mode", "timed", "--kernel", "grug", "--grid", "128", "--out", out]
                       + extra, capture_output=True, text=True)
    if p.returncode != expect:
        fail(f"grugsim run exited {p.returncode}, expected {expect}:\n{p.stdout}{p.stderr}")
    return p.stdout + p.stderr


def value(stats, key):
    if key not in stats:
        fail(f"no statistic {key}")
    return stats[key]["value"]


def main():
    grugsim, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    a, b = os.path.join(work, "a"), os.path.join(work, "b")
    text = run(grugsim, a, TRAFFIC)
    for want in (r"agreement with Embree\s+100\.0000%", r"match with native reference\s+100\.0000%"):
        if not re.search(want, text):
            fail(f"the summary has no line matching {want!r}:\n{text}")
    with open(os.path.join(a, "stats.json"), encoding="utf-8") as f:
        stats = json.load(f)

    # Every initiator in the bus and the memory; the parts add up to the totals.
    cores = sorted({int(m.group(1)) for k in stats
                    for m in [re.match(r"bus\.simt\.core(\d+)\.requests$", k)] if m})
    pipes = sorted({int(m.group(1)) for k in stats
                    for m in [re.match(r"bus\.grug\.pipeline(\d+)\.requests$", k)] if m})
    if cores != list(range(len(cores))) or len(cores) < 8:
        fail(f"SIMT cores on the bus: {cores} (expected 0..n-1, at least 8: 1024 threads)")
    if not pipes:
        fail("no GrUG pipeline on the bus")
    for total, part in (("bus.simt", [f"bus.simt.core{c}" for c in cores]),
                        ("bus.grug", [f"bus.grug.pipeline{p}" for p in pipes])):
        for s in ("requests", "bytes", "reads", "writes"):
            whole = value(stats, f"{total}.{s}")
            parts = sum(value(stats, f"{p}.{s}") for p in part)
            if whole != parts:
                fail(f"{total}.{s} = {whole}, but its initiators sum to {parts}")
    mem = "memory.initiators."
    names = [k[len(mem):-len(".requests")] for k in stats
             if k.startswith(mem) and k.endswith(".requests")]
    for want in ("host", "simt.core0", "grug.pipeline" + str(pipes[0]), "traffic.noise",
                 "traffic.dma"):
        if want not in names:
            fail(f"memory.initiators has no {want} (has {names})")
    requests = sum(value(stats, f"{mem}{n}.requests") for n in names)
    if requests != value(stats, "memory.reads") + value(stats, "memory.writes"):
        fail(f"the initiators' {requests} memory requests are not memory.reads + memory.writes")
    for g, kind in (("noise", "reads"), ("dma", "writes")):
        n = value(stats, f"traffic.{g}.{kind}")
        if n == 0 or n != value(stats, f"traffic.{g}.requests"):
            fail(f"traffic.{g}: {n} {kind} of {value(stats, f'traffic.{g}.requests')} requests")
        if value(stats, f"bus.traffic.{g}.requests") != value(stats, f"traffic.{g}.requests"):
            fail(f"the bus saw another number of traffic.{g} requests than it issued")

    # DRAM: each access of each module is a hit, a miss or a conflict; histograms keep it all.
    for m in range(8):
        g = f"memory.module{m}."
        rows = sum(value(stats, g + k) for k in ("row_hits", "row_misses", "row_conflicts"))
        if rows != value(stats, g + "accesses"):
            fail(f"module{m}: {rows} row events for {value(stats, g + 'accesses')} accesses")
    overflowing = [k for k, s in stats.items()
                   if s["type"] == "histogram" and s.get("auto_width") and s["overflow"]]
    if overflowing:
        fail(f"auto-width histograms with overflow: {overflowing}")

    # Deterministic: the same run again gives every statistic but the host-time ones.
    run(grugsim, b, TRAFFIC)
    with open(os.path.join(b, "stats.json"), encoding="utf-8") as f:
        again = json.load(f)
    host = re.compile(r"host_seconds|seconds$|per_second|provenance\.|scene\.cache")
    differ = [k for k in stats if not host.search(k) and stats[k] != again.get(k)]
    if differ:
        fail(f"a second run differs in {len(differ)} statistics, e.g. {differ[:5]}")

    # tools/initiators.py: one row per group.
    p = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "initiators.py"),
                        os.path.join(a, "stats.json"), "--group"], capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"tools/initiators.py exited {p.returncode}: {p.stderr}")
    groups = [line.split()[0] for line in p.stdout.splitlines()[1:]]
    if groups != ["grug", "host", "simt", "traffic"]:
        fail(f"tools/initiators.py --group printed rows {groups}:\n{p.stdout}")

    # tools/plot_stats.py: one figure per per-core statistic, none per core.
    plots = os.path.join(work, "plots")
    p = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "plot_stats.py"),
                        os.path.join(a, "stats.json"), "--out", plots], capture_output=True,
                       text=True)
    if p.returncode != 0:
        fail(f"tools/plot_stats.py exited {p.returncode}: {p.stderr}")
    drawn = set(os.listdir(plots))
    for want in ("instances_bus_simt_coreN_latency_cycles.png",
                 "instances_memory_initiators_simt_coreN_queue_cycles.png",
                 "histogram_traffic_noise_latency_cycles.png"):
        if want not in drawn:
            fail(f"tools/plot_stats.py drew no {want} (drew {sorted(drawn)[:8]}...)")
    per_core = [f for f in drawn if re.search(r"_core\d+_|_pipeline\d+_", f)]
    if per_core:
        fail(f"tools/plot_stats.py drew per-core figures: {per_core[:4]}")

    # A writing generator over the scene's memory: a configuration error naming both, found
    # before the run (exit status 2, docs/cli.md).
    text = run(grugsim, os.path.join(work, "bad"),
               ["--set", "traffic.generators=dma", "--set", "traffic.dma.read_fraction=0.5",
                "--set", "traffic.dma.base=0x90000000"], expect=2)
    if not re.search(r"traffic generator 'traffic_dma' writes into \[0x90000000, 0x94000000\), "
                     r"which overlaps region '\w+'", text):
        fail(f"no overlap error naming the generator and the region:\n{text}")
    print(f"contention_test: passed: {len(cores)} SIMT cores, {len(pipes)} GrUG pipelines, "
          f"{len(names)} memory initiators, {requests} memory requests")


if __name__ == "__main__":
    main()
