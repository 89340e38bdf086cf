"""trace_test.py GRUGSIM WORKDIR SCENE RUNAWAY_ELF: the trace and the register-access log of
`grugsim run`, end to end (docs/trace.md).

1. A timed 16x16 frame with a gzip trace and log.registers=grug,simt: the .gz file decompresses
   to valid JSON with the expected tracks (bus per initiator, memory modules, GrUG pipelines
   and their fetches, SIMT cores, the two register blocks), registers.log has the driver's
   GrUG CTRL write that enables the unit and the SIMT START write, with their fields, and no
   line of an unselected block; the statistics equal those of the same run without trace and
   log, apart from host times.
2. A cycle window: no complete event starts outside it.
3. trace.initiators=simt.core0: every complete event is that core's.
4. A run that ends by a fault (the watchdog stops a firmware that never exits, exit status 3):
   the gzip trace is still a complete stream of valid JSON.
Prints "trace_test: passed" and exits 0, else names the failed check and exits 1."""
import gzip
import json
import os
import re
import subprocess
import sys

HOST_WORDS = ("seconds", "per_second")


def fail(msg):
    print(f"trace_test: FAILED: {msg}")
    sys.exit(1)


def run(grugsim, args, status=0):
    p = subprocess.run([grugsim] + args, capture_output=True, text=True)
    if p.returncode != status:
        fail(f"grugsim {' '.join(args)} exited {p.returncode}, expected {status}:\n"
             f"{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p


def load_trace(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8") as f:
        try:
            return json.load(f)
        except (json.JSONDecodeError, EOFError, OSError) as e:
            fail(f"{path} is not valid (gzip) JSON: {e}")


def tracks(doc):
    """(pid, tid) -> "process/thread" from the metadata events."""
    procs, threads = {}, {}
    for e in doc["traceEvents"]:
        if e["ph"] == "M" and e["name"] == "process_name":
            procs[e["pid"]] = e["args"]["name"]
    for e in doc["traceEvents"]:
        if e["ph"] == "M" and e["name"] == "thread_name":
            threads[(e["pid"], e["tid"])] = f"{procs[e['pid']]}/{e['args']['name']}"
    return threads


def slices(doc):
    names = tracks(doc)
    return [(names[(e["pid"], e["tid"])], e) for e in doc["traceEvents"] if e["ph"] == "X"]


def model_stats(path):
    with open(path, encoding="utf-8") as f:
        stats = json.load(f)
    return {k: v for k, v in stats.items()
            if not any(w in k for w in HOST_WORDS) and not k.startswith("provenance")}


def main():
    grugsim, work, scene, runaway = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    frame = ["run", "--scene", scene, "--width", "16", "--height", "16", "--grid", "128",
             "--mode", "timed"]

    # 1. gzip trace and register log; statistics as without them.
    out = os.path.join(work, "traced")
    trace = os.path.join(work, "frame.json.gz")
    run(grugsim, frame + ["--out", out, "--set", f"trace.file={trace}",
                          "--set", "log.registers=grug,simt"])
    run(grugsim, frame + ["--out", os.path.join(work, "plain")])
    if model_stats(os.path.join(out, "stats.json")) != model_stats(
            os.path.join(work, "plain", "stats.json")):
        fail("the statistics of the traced run differ from the plain run's")
    with open(trace, "rb") as f:
        if f.read(2) != b"\x1f\x8b":
            fail(f"{trace} is not gzip")
    doc = load_trace(trace)
    have = set(tracks(doc).values())
    for want in (r"bus/host", r"bus/simt\.core0", r"bus/grug\.pipeline[0-9]+",
                 r"memory/module0", r"grug/pipeline[0-9]+", r"grug/pipeline[0-9]+ fetch",
                 r"simt/core0", r"simt/core29", r"registers/grug", r"registers/simt"):
        if not any(re.fullmatch(want, t) for t in have):
            fail(f"no track {want} in {sorted(have)}")
    kinds = {(t.split("/")[0], e["name"].split(" ")[0]) for t, e in slices(doc)}
    for want in (("grug", "miss"), ("grug", "line"), ("simt", "kernel"),
                 ("simt", "stall"), ("registers", "write"), ("registers", "read")):
        if want not in kinds:
            fail(f"no {want[1]} event on a {want[0]} track")
    with open(os.path.join(out, "registers.log"), encoding="utf-8") as f:
        log = f.read().splitlines()
    enable = [l for l in log if " host grug write CTRL@0x008 " in l and "CTRL.ENABLE=1" in l]
    if not enable or not enable[0].endswith(" OK"):
        fail(f"no GrUG CTRL write enabling the unit in registers.log:\n" + "\n".join(log[:40]))
    start = [l for l in log if " host simt write CTRL@0x014 0x00000001 CTRL.START=1 OK" in l]
    if not start:
        fail("no SIMT CTRL.START write in registers.log")
    others = [l for l in log if l.split(" ")[5] not in ("grug", "simt")]
    if others:
        fail(f"unselected blocks in registers.log: {others[:3]}")
    print(f"trace_test: {enable[0]}")
    print(f"trace_test: {start[0]}")

    # 2. A window of cycles [20000, 40000): no event starts outside it (ts in us, 1 GHz).
    windowed = os.path.join(work, "window.json")
    run(grugsim, frame + ["--out", os.path.join(work, "window"), "--set", f"trace.file={windowed}",
                          "--set", "trace.start_cycle=20000", "--set", "trace.stop_cycle=40000"])
    events = slices(load_trace(windowed))
    if not events:
        fail("the window kept no event")
    outside = [e for _, e in events if not 20.0 <= float(e["ts"]) < 40.0]
    if outside:
        fail(f"{len(outside)} events outside the window, e.g. {outside[0]}")

    # 3. Only simt.core0: its bus grants, its memory reservations, its SIMT track.
    core0 = os.path.join(work, "core0.json")
    run(grugsim, frame + ["--out", os.path.join(work, "core0"), "--set", f"trace.file={core0}",
                          "--set", "trace.initiators=simt.core0"])
    events = slices(load_trace(core0))
    if not events:
        fail("the initiator filter kept no event")
    foreign = [(t, e) for t, e in events
               if not (t in ("bus/simt.core0", "simt/core0")
                       or e.get("args", {}).get("initiator") == "simt.core0")]
    if foreign:
        fail(f"{len(foreign)} events of other initiators, e.g. {foreign[0]}")
    if not any(t.startswith("memory/") for t, _ in events):
        fail("no memory event of simt.core0")

    # 4. A run stopped by the watchdog: exit status 3, the gzip trace is valid.
    faulted = os.path.join(work, "fault.json.gz")
    run(grugsim, ["run", "--scene", scene, "--width", "8", "--height", "8", "--grid", "128",
                  "--set", f"run.firmware={runaway}", "--set", "run.max_cycles=200000",
                  "--mode", "timed", "--set", f"trace.file={faulted}",
                  "--out", os.path.join(work, "fault")],
        status=3)
    doc = load_trace(faulted)
    if not any(e["ph"] == "X" for e in doc["traceEvents"]):
        fail("the faulted run's trace has no event")
    print("trace_test: passed")


if __name__ == "__main__":
    main()
