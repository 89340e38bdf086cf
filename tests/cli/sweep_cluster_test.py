"""sweep_cluster_test.py GRUGSIM WORKDIR: tools/sweep.py on a real Dask cluster.

Starts `dask scheduler` and two `dask worker` processes on localhost (TCP), runs a 6-point sweep
of small frames against it and kills one worker (SIGKILL) as soon as the first point is done:
the sweep must still end with all 6 rows, each with the statistics of the same point run
serially (a one-worker LocalCluster), host-time statistics aside. Then resume: the same spec
runs nothing, and a spec with one more mode runs only the new points; `sweep.py plot` draws the
12 rows. Exit status 0 on success; every failure names what differed."""
import csv
import json
import os
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.path.join(ROOT, "tools", "sweep.py")
BIN = os.path.dirname(sys.executable)
HOST_WORDS = ("seconds", "per_second", "mips", "host", "cache_hits", "cache_stores")


def fail(msg):
    print(f"sweep_cluster_test: FAILED: {msg}", flush=True)
    sys.exit(1)


def rows(folder):
    with open(os.path.join(folder, "results.csv"), newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def model_stats(row):
    """The statistics columns of a row that describe the model, not the host."""
    skip = {"point", "name", "status", "host_seconds", "host", "worker", "grugsim_version",
            "binary_sha256", "stderr_tail"}
    return {k: v for k, v in row.items()
            if k not in skip and not any(w in k for w in HOST_WORDS)}


def sweep(grugsim, spec, out, *extra):
    cmd = [sys.executable, SWEEP, spec, "--out", out, "--grugsim", grugsim, *extra]
    print("+ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, capture_output=True, text=True)
    print(p.stdout + p.stderr, flush=True)
    return p


def main():
    grugsim, work = sys.argv[1], sys.argv[2]
    subprocess.run(["rm", "-rf", work], check=True)
    os.makedirs(work)
    spec = os.path.join(work, "spec.json")
    points = {"scenes": [os.path.join(ROOT, "scenes", "cornell_box.glb")],
              "kernels": ["kdtree", "grug"], "modes": ["timed"], "width": 32, "height": 32,
              "set": {"run.grid": [128, 256, 512]}}
    with open(spec, "w", encoding="utf-8") as f:
        json.dump(points, f)

    sched_file = os.path.join(work, "scheduler.json")
    procs = []
    try:
        procs.append(subprocess.Popen(
            [os.path.join(BIN, "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", sched_file],
            stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, "scheduler.log"), "w")))
        for _ in range(300):
            if os.path.exists(sched_file):
                break
            time.sleep(0.1)
        else:
            fail("the scheduler did not write its address")
        time.sleep(0.2)
        with open(sched_file, encoding="utf-8") as f:
            address = json.load(f)["address"]
        workers = []
        for i in range(2):
            workers.append(subprocess.Popen(
                [os.path.join(BIN, "dask"), "worker", "--scheduler-file", sched_file,
                 "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1", "--no-dashboard",
                 "--name", f"w{i}"],
                stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, f"worker{i}.log"), "w")))
        procs += workers
        import distributed
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)

        # The sweep on the cluster; one worker killed once the first point is done.
        out = os.path.join(work, "cluster")
        cmd = [sys.executable, SWEEP, spec, "--out", out, "--grugsim", grugsim,
               "--scheduler", address]
        print("+ " + " ".join(cmd), flush=True)
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        killed = False
        deadline = time.time() + 600
        while p.poll() is None and time.time() < deadline:
            done = [d for d in os.listdir(os.path.join(out, "points"))] if os.path.isdir(
                os.path.join(out, "points")) else []
            finished = sum(os.path.exists(os.path.join(out, "points", d, "result.json"))
                           for d in done)
            if not killed and finished:
                workers[1].send_signal(signal.SIGKILL)
                killed = finished
                print(f"sweep_cluster_test: killed worker w1 after {finished} point(s)", flush=True)
            time.sleep(0.05)
        text = p.communicate(timeout=60)[0]
        print(text, flush=True)
        if p.returncode != 0:
            fail(f"the cluster sweep exited with {p.returncode}")
        if not killed or killed > 4:
            fail("the sweep ended before a worker could be killed with points still to run")
        cluster_rows = rows(out)
        if len(cluster_rows) != 6 or any(r["status"] != "0" for r in cluster_rows):
            fail(f"expected 6 successful rows, got {[(r['name'], r['status']) for r in cluster_rows]}")
        by_worker = {w: sum(r["worker"] == w for r in cluster_rows) for w in ("w0", "w1")}
        print(f"sweep_cluster_test: points per worker {by_worker}", flush=True)
        if by_worker["w0"] < 6 - killed:
            fail(f"the surviving worker w0 ran {by_worker['w0']} points, expected at least "
                 f"the {6 - killed} left when w1 was killed")

        # The same points one after another.
        serial = os.path.join(work, "serial")
        if sweep(grugsim, spec, serial, "--workers", "1").returncode != 0:
            fail("the serial sweep failed")
        serial_rows = {r["point"]: r for r in rows(serial)}
        for r in cluster_rows:
            s = serial_rows.get(r["point"])
            if s is None:
                fail(f"point {r['name']} is missing from the serial sweep")
            a, b = model_stats(r), model_stats(s)
            diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            if diff:
                fail(f"point {r['name']}: {len(diff)} statistics differ from the serial run, "
                     f"e.g. {diff[0]}: {a.get(diff[0])} vs {b.get(diff[0])}")
            if float(r["sim.cycles"]) <= 0:
                fail(f"point {r['name']}: no simulated cycles")

        # Resume: nothing to run; then one more mode runs only its six points.
        p = sweep(grugsim, spec, out, "--scheduler", address)
        if p.returncode != 0 or "6 already done, 0 to run" not in p.stdout:
            fail("a rerun of the same spec ran points again")
        points["modes"] = ["timed", "functional"]
        with open(spec, "w", encoding="utf-8") as f:
            json.dump(points, f)
        p = sweep(grugsim, spec, out, "--scheduler", address)
        if p.returncode != 0 or "6 already done, 6 to run" not in p.stdout:
            fail("a spec with one more value did not run exactly the new points")
        if len(rows(out)) != 12:
            fail(f"expected 12 rows after the second spec, got {len(rows(out))}")

        # A plot of the results: cycles over the grid, one line per kernel, a panel per mode.
        png = os.path.join(work, "cycles.png")
        p = subprocess.run([sys.executable, SWEEP, "plot", out, "--x", "run.grid", "--y",
                            "sim.cycles", "--group", "run.kernel", "--facet", "platform.mode",
                            "--out", png], capture_output=True, text=True)
        print(p.stdout + p.stderr, flush=True)
        if p.returncode != 0 or not os.path.getsize(png):
            fail("sweep.py plot did not draw the results")
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
    print("sweep_cluster_test: passed: 6 points on two workers, one killed, equal to the serial "
          "run; the rerun ran nothing, the new value only its points", flush=True)


if __name__ == "__main__":
    main()
