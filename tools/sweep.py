#!/usr/bin/env python3
"""Design-space sweeps of `grugsim run` on Dask distributed (docs/sweep.md).

    tools/sweep.py SPEC --out DIR [--workers N | --scheduler ADDRESS] [--grugsim PATH]
                   [--dry-run] [--force] [--scene-cache DIR | --no-scene-cache]
    tools/sweep.py plot DIR --x KEY --y STAT [--group KEY] [--facet KEY] [--out FILE]

SPEC is a JSON file; the sweep is the cross product of its lists:

    {"scenes": ["scenes/stanford_bunny.glb"], "kernels": ["kdtree", "grug"],
     "modes": ["timed"], "width": 64, "height": 64,
     "set": {"grug.cache.size": [16384, 65536], "memory.modules": [4, 8]},
     "points": [{"run.kernel": "grug", "run.grid": 128}],
     "exclude": [{"run.kernel": "kdtree", "grug.cache.size": 16384}]}

"scenes", "kernels", "modes", "width" and "height" are shorthands for the keys run.scene,
run.kernel, platform.mode, run.width and run.height; "set" holds any config key, each with one
value or a list. "points" adds explicit points (each overrides the first value of every key);
"exclude" drops every point that matches all the keys of one entry. Scene paths are taken
relative to the spec's folder, then the current folder, then the project root.

Each point is one `grugsim run` process on a Dask worker: by default a LocalCluster on this
machine with one single-threaded worker process per core (--workers N), bound to localhost;
--scheduler tcp://HOST:PORT uses a running cluster (its workers must see the same paths). The
compiled scenes go to a shared cache (DIR/scene-cache unless --scene-cache names another, off
with --no-scene-cache), so a point costs its simulation. DIR/results.csv has one row per
point: status, host seconds, every varying key, every statistic flattened, provenance. A rerun
skips the points already done (same config, scene bytes and simulator binary); --force reruns
them. A point that fails is a row with its exit status and the tail of its stderr.
"""
import argparse
import csv
import hashlib
import itertools
import json
import logging
import os
import socket
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV_PYTHON = os.path.join(ROOT, ".venv", "bin", "python")

SHORTHANDS = [("scenes", "run.scene"), ("kernels", "run.kernel"), ("modes", "platform.mode"),
              ("width", "run.width"), ("height", "run.height")]
SPEC_KEYS = {name for name, _ in SHORTHANDS} | {"set", "points", "exclude", "//"}
# Statistics that measure the host, not the model: left out of comparisons between runs.
HOST_STAT_WORDS = ("seconds", "per_second", "mips", "host")


class SweepError(Exception):
    """A bad spec, a missing file: the message names the input and the place."""


def require_dask():
    """Returns dask.distributed; runs the script again under the project's venv when this
    interpreter lacks it (before any work), or exits naming tools/setup.sh."""
    try:
        import distributed  # noqa: F401
        return distributed
    except ImportError:
        if os.path.exists(VENV_PYTHON) and os.path.realpath(sys.executable) != os.path.realpath(VENV_PYTHON):
            os.execv(VENV_PYTHON, [VENV_PYTHON] + sys.argv)
        sys.exit("sweep: needs dask distributed: run tools/setup.sh (it installs it in .venv)")


# ---------------------------------------------------------------------------- the spec

def load_spec(path):
    try:
        with open(path, encoding="utf-8") as f:
            spec = json.load(f)
    except OSError as e:
        raise SweepError(f"{path}: cannot read the spec: {e.strerror}")
    except ValueError as e:
        raise SweepError(f"{path}: not JSON: {e}")
    if not isinstance(spec, dict):
        raise SweepError(f"{path}: the spec must be a JSON object")
    unknown = sorted(set(spec) - SPEC_KEYS)
    if unknown:
        raise SweepError(f"{path}: unknown spec field(s) {', '.join(unknown)}; expected "
                         f"{', '.join(sorted(SPEC_KEYS - {'//'}))}")
    return spec


def as_list(path, field, value):
    values = value if isinstance(value, list) else [value]
    if not values:
        raise SweepError(f"{path}: '{field}' is an empty list")
    for v in values:
        if not isinstance(v, (str, int, float, bool)):
            raise SweepError(f"{path}: '{field}': {json.dumps(v)} is not a string, number or boolean")
    return values


def resolve_scene(path, spec_dir, scene):
    if os.path.isabs(scene):
        candidates = [scene]
    else:
        candidates = [os.path.join(spec_dir, scene), os.path.join(os.getcwd(), scene),
                      os.path.join(ROOT, scene)]
    for c in candidates:
        if os.path.isfile(c):
            return os.path.realpath(c)
    raise SweepError(f"{path}: scene '{scene}' not found (looked in the spec's folder, the "
                     "current folder and the project root)")


def expand(spec, path):
    """The spec's points, in order: a list of {config key: value} dicts."""
    axes = []
    for name, key in SHORTHANDS:
        if name in spec:
            axes.append((key, as_list(path, name, spec[name])))
    sets = spec.get("set", {})
    if not isinstance(sets, dict):
        raise SweepError(f"{path}: 'set' must be an object of config keys")
    for key, value in sets.items():
        if any(key == k for k, _ in axes):
            raise SweepError(f"{path}: config key '{key}' is given twice")
        axes.append((key, as_list(path, f"set.{key}", value)))
    keys = [k for k, _ in axes]
    points = [dict(zip(keys, combo)) for combo in itertools.product(*[v for _, v in axes])
              ] if axes or not spec.get("points") else []
    first = {k: v[0] for k, v in axes}
    for i, extra in enumerate(spec.get("points", [])):
        if not isinstance(extra, dict):
            raise SweepError(f"{path}: points[{i}] must be an object of config keys")
        points.append({**first, **extra})
    excludes = spec.get("exclude", [])
    for i, ex in enumerate(excludes):
        if not isinstance(ex, dict) or not ex:
            raise SweepError(f"{path}: exclude[{i}] must be a non-empty object of config keys")
    points = [p for p in points
              if not any(all(p.get(k) == v for k, v in ex.items()) for ex in excludes)]
    spec_dir = os.path.dirname(os.path.abspath(path))
    unique, seen = [], set()
    for p in points:
        if "run.scene" in p:
            p["run.scene"] = resolve_scene(path, spec_dir, str(p["run.scene"]))
        canon = json.dumps(p, sort_keys=True)
        if canon not in seen:
            seen.add(canon)
            unique.append(p)
    if not unique:
        raise SweepError(f"{path}: the spec has no points (every point excluded?)")
    return unique


def file_digest(path, cache={}):
    if path not in cache:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        cache[path] = h.hexdigest()
    return cache[path]


def point_id(point, binary_digest):
    """Same config, same scene bytes, same simulator binary: the same id."""
    ident = {"config": point, "binary": binary_digest}
    if "run.scene" in point:
        ident["scene"] = file_digest(point["run.scene"])
    return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]


def point_name(point, varying):
    parts = []
    for k in varying:
        if k not in point:
            continue
        v = point[k]
        if k == "run.scene":
            v = os.path.splitext(os.path.basename(str(v)))[0]
        parts.append(f"{k.split('.')[-1]}={v}")
    return ",".join(parts) or "point"


def value_text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


# ---------------------------------------------------------------------------- one point

def flatten_stats(stats):
    """{key: value} from stats.json: numbers and text stats (provenance.*) as they are,
    breakdowns as key.part; histograms and series are left to the point's own stats.json."""
    flat = {}
    for key, entry in stats.items():
        if not isinstance(entry, dict) or "value" not in entry:
            continue
        v = entry["value"]
        if isinstance(v, bool):
            flat[key] = int(v)
        elif isinstance(v, (int, float)):
            flat[key] = v
        elif isinstance(v, str) and entry.get("type") == "text":  # provenance.*
            flat[key] = v
        elif isinstance(v, dict):
            for part, x in v.items():
                if isinstance(x, (int, float)) and not isinstance(x, bool):
                    flat[f"{key}.{part}"] = x
    return flat


def compile_group(point):
    """What grugsim run's scene cache keys on, from the point (grugsim's defaults where the point
    says nothing): points of one group share one compiled scene."""
    kernel = point.get("run.kernel", "grug")
    grug = (point.get("run.grid", 512), point.get("run.cell_order", "xmajor")) if kernel == "grug" else ()
    kd = tuple(sorted((k, json.dumps(v)) for k, v in point.items() if k.startswith("kd.")))
    return (point.get("run.scene", ""), kernel, grug, kd)


def run_point_after(_leader, *args):
    """run_point once the group's first point is done (its result is not used): that point
    fills the scene cache, so this one reads it instead of compiling the same scene again."""
    return run_point(*args)


def run_point(grugsim, point, out_dir, scene_cache, timeout):
    """Runs one point (on a worker): returns its result row fields and its stats."""
    os.makedirs(out_dir, exist_ok=True)
    stats_path = os.path.join(out_dir, "stats.json")
    if os.path.exists(stats_path):  # an earlier attempt's (--force, a retry): never read back
        os.remove(stats_path)
    cmd = [grugsim, "run", "--out", out_dir]
    if scene_cache:
        cmd += ["--scene-cache", scene_cache]
    for k, v in sorted(point.items()):
        cmd += ["--set", f"{k}={value_text(v)}"]
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                           env={**os.environ, "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE": "1"})
        status, stdout, stderr = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        status = "timeout"
        stdout = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        stderr = (e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or ""))
        stderr += f"\nsweep: killed after {timeout} s"
    except OSError as e:
        status, stdout, stderr = "error", "", f"sweep: cannot run {grugsim}: {e.strerror}"
    wall = time.time() - t0
    with open(os.path.join(out_dir, "sweep.log"), "w", encoding="utf-8") as f:
        f.write(" ".join(cmd) + "\n\n" + stdout + "\n" + stderr)
    stats, meta = {}, {}
    try:
        with open(stats_path, encoding="utf-8") as f:
            raw = json.load(f)
        stats = flatten_stats(raw)
        meta = {k: {"unit": e.get("unit", ""), "desc": e.get("desc", "")}
                for k, e in raw.items() if isinstance(e, dict)}
    except (OSError, ValueError):
        pass
    tail = "\n".join(stderr.strip().splitlines()[-5:]) if status != 0 else ""
    try:
        from distributed import get_worker
        worker = str(get_worker().name)
    except (ImportError, ValueError):
        worker = ""
    return {"status": status, "host_seconds": round(wall, 3), "host": socket.gethostname(),
            "worker": worker,
            "stderr_tail": tail, "stats": stats, "meta": meta}


# ---------------------------------------------------------------------------- the sweep

def provenance(grugsim):
    try:
        version = subprocess.run([grugsim, "--version"], capture_output=True, text=True,
                                 timeout=30).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        version = ""
    return {"grugsim": grugsim, "grugsim_version": version, "binary_sha256": file_digest(grugsim)}


def open_client(scheduler, workers, distributed):
    """A client of the scheduler at `scheduler`, or of a new LocalCluster on localhost with
    `workers` single-threaded worker processes (0: one per core)."""
    if scheduler:
        try:
            return distributed.Client(scheduler, timeout="30s"), None
        except OSError as e:
            raise SweepError(f"--scheduler {scheduler}: cannot connect: {e}")
    workers = workers or os.cpu_count() or 1
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       silence_logs=40)
    return distributed.Client(cluster), cluster


class Progress:
    """One line per finished point: done/total, its status, running, failed and an ETA."""

    def __init__(self, total, slots, log):
        self.total, self.slots, self.log, self.t0 = total, slots, log, time.time()
        self.done = self.failed = 0

    def report(self, name, row):
        self.done += 1
        ok = row["status"] == 0
        self.failed += not ok
        left = self.total - self.done
        eta = (time.time() - self.t0) / self.done * left
        self.log(f"[{self.done}/{self.total}] {name}: "
                 + ("ok" if ok else f"FAILED (status {row['status']})")
                 + f" {row['host_seconds']:.1f} s | running {min(left, self.slots)}, "
                 + f"failed {self.failed}, ETA {eta:.0f} s")
        if not ok and row["stderr_tail"]:
            for err in row["stderr_tail"].splitlines():
                self.log(f"    {err}")


def write_results(out, rows, varying, meta):
    """results.csv (and results.parquet when pandas and pyarrow are importable)."""
    stat_keys = sorted({k for r in rows for k in r["stats"]})
    fixed = ["point", "name", "status", "host_seconds", "host", "worker", "grugsim_version",
             "binary_sha256"]
    columns = fixed + varying + stat_keys + ["stderr_tail"]
    path = os.path.join(out, "results.csv")
    tmp = path + ".tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([r.get(c, "") for c in fixed]
                       + [value_text(r["config"].get(k, "")) for k in varying]
                       + [r["stats"].get(k, "") for k in stat_keys] + [r["stderr_tail"]])
    os.replace(tmp, path)
    with open(os.path.join(out, "stats_meta.json"), "w", encoding="utf-8") as f:
        json.dump(meta, f, indent=1, sort_keys=True)
    try:
        import pandas
        import pyarrow  # noqa: F401
    except ImportError:
        return [path]
    pandas.read_csv(path).to_parquet(os.path.join(out, "results.parquet"))
    return [path, os.path.join(out, "results.parquet")]


def run_sweep(spec, spec_path, out, grugsim, workers=0, scheduler=None, force=False,
              scene_cache=None, timeout=3600.0, dry_run=False, log=None):
    """Runs `spec` (a dict; `spec_path` names it in messages and anchors relative scene paths)
    into `out`. scene_cache: None for OUT/scene-cache, "" for none, else a folder. Returns the
    rows in spec order (each with "config", "status", "stats" (flattened), "out" (the point's
    grugsim output folder), ...) and the number of failed points; nothing with dry_run."""
    log = log or (lambda line: print(line, flush=True))
    if not dry_run:
        require_dask()  # may run the script again under the venv: before the first line
    points = expand(spec, spec_path)
    grugsim = os.path.realpath(grugsim)
    if not os.access(grugsim, os.X_OK):
        raise SweepError(f"--grugsim {grugsim}: not an executable (build it, or name one)")
    varying = [k for k in points[0] if len({json.dumps(p.get(k)) for p in points}) > 1]
    varying += sorted({k for p in points for k in p if k not in points[0]} - set(varying))
    out = os.path.abspath(out)
    prov = provenance(grugsim)
    ids = [point_id(p, prov["binary_sha256"]) for p in points]
    todo, rows = [], {}
    for pid, p in zip(ids, points):
        result = os.path.join(out, "points", pid, "result.json")
        done = None
        if not force and os.path.exists(result):
            try:
                with open(result, encoding="utf-8") as f:
                    done = json.load(f)
            except (OSError, ValueError):
                done = None
        if done is not None and done.get("status") == 0:
            rows[pid] = done
        else:  # expand() gave each point once
            todo.append((pid, point_name(p, varying), p))
    if dry_run:
        for pid, p in zip(ids, points):
            state = "done" if pid in rows else "to run"
            log(f"{pid}  {state:<6}  " + " ".join(f"{k}={value_text(v)}" for k, v in p.items()))
        log(f"{len(points)} points, {len(todo)} to run")
        return [], 0
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "spec.json"), "w", encoding="utf-8") as f:
        json.dump(spec, f, indent=1)
    log(f"sweep: {len(points)} points, {len(points) - len(todo)} already done, {len(todo)} to run")
    meta = {}
    if todo:
        distributed = require_dask()
        client, cluster = open_client(scheduler, workers, distributed)
        try:
            info = client.scheduler_info(n_workers=-1)
            dashboard = (client.dashboard_link if "dashboard" in info.get("services", {})
                         else "off (the scheduler runs none; bokeh provides it)")
            log(f"sweep: dask scheduler {client.scheduler.address}, {len(info['workers'])} "
                f"workers, dashboard {dashboard}")
            cache = os.path.abspath(os.path.join(out, "scene-cache")) if scene_cache is None \
                else (os.path.abspath(scene_cache) if scene_cache else "")
            # With the cache, each compile group's first point runs before the others of its
            # group (they depend on it), so the scene is compiled once, not once per worker.
            futures, leaders = {}, {}
            for pid, name, p in todo:
                args = (grugsim, p, os.path.join(out, "points", pid), cache, timeout)
                leader = leaders.get(compile_group(p)) if cache else None
                if leader is None:
                    fut = client.submit(run_point, *args, key=f"point-{pid}", pure=False,
                                        retries=2, priority=1)
                    leaders[compile_group(p)] = fut
                else:
                    fut = client.submit(run_point_after, leader, *args, key=f"point-{pid}",
                                        pure=False, retries=2)
                futures[fut] = (pid, name, p)
            progress = Progress(len(todo), max(1, len(info["workers"])), log)
            for fut in distributed.as_completed(futures):
                pid, name, p = futures[fut]
                try:
                    r = fut.result()
                except Exception as e:  # the worker died too often, or the task raised
                    r = {"status": "lost", "host_seconds": 0.0, "host": "", "worker": "",
                         "stderr_tail": f"sweep: {type(e).__name__}: {e}", "stats": {}, "meta": {}}
                meta.update(r.pop("meta"))
                row = {"point": pid, "name": name, "config": p, **r,
                       "grugsim_version": prov["grugsim_version"],
                       "binary_sha256": prov["binary_sha256"]}
                os.makedirs(os.path.join(out, "points", pid), exist_ok=True)
                with open(os.path.join(out, "points", pid, "result.json"), "w",
                          encoding="utf-8") as f:
                    json.dump(row, f, indent=1)
                rows[pid] = row
                progress.report(name, row)
        finally:
            # Workers still heartbeating into a closing scheduler log connection errors that
            # say nothing about the sweep.
            logging.getLogger("distributed").setLevel(logging.CRITICAL)
            client.close()
            if cluster is not None:
                cluster.close()
    if os.path.exists(os.path.join(out, "stats_meta.json")):
        with open(os.path.join(out, "stats_meta.json"), encoding="utf-8") as f:
            meta = {**json.load(f), **meta}
    ordered = []
    for pid in ids:
        row = dict(rows[pid])
        row["out"] = os.path.join(out, "points", pid)
        ordered.append(row)
    written = write_results(out, ordered, varying, meta)
    failed = sum(r["status"] != 0 for r in ordered)
    log(f"sweep: wrote {', '.join(written)}: {len(ordered)} rows, {failed} failed")
    return ordered, failed


def sweep(args):
    spec = load_spec(args.spec)
    _, failed = run_sweep(spec, args.spec, args.out, args.grugsim, workers=args.workers,
                          scheduler=args.scheduler, force=args.force,
                          scene_cache="" if args.no_scene_cache else args.scene_cache,
                          timeout=args.timeout, dry_run=args.dry_run)
    return 1 if failed else 0


# ---------------------------------------------------------------------------- plots

def read_results(folder):
    path = os.path.join(folder, "results.csv")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise SweepError(f"{path}: cannot read: {e.strerror} (run the sweep first)")
    meta = {}
    try:
        with open(os.path.join(folder, "stats_meta.json"), encoding="utf-8") as f:
            meta = json.load(f)
    except (OSError, ValueError):
        pass
    return rows, meta


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def axis_label(key, meta):
    m = meta.get(key) or meta.get(key.rsplit(".", 1)[0]) or {}
    unit = m.get("unit", "")
    return f"{key} ({unit})" if unit else key


def plot(args):
    rows, meta = read_results(args.dir)
    rows = [r for r in rows if r.get("status") == "0"]
    if not rows:
        raise SweepError(f"{args.dir}/results.csv: no successful point to plot")
    for key in [args.x, args.y] + [k for k in (args.group, args.facet) if k]:
        if key not in rows[0]:
            raise SweepError(f"{args.dir}/results.csv has no column '{key}' (columns: "
                             f"{', '.join(k for k in rows[0] if not k.startswith(('sim.', 'bus.', 'simt.')))}, ...)")
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import plot_common
    plt = plot_common.pyplot("sweep plot")
    facets = sorted({r[args.facet] for r in rows}) if args.facet else [None]
    groups = sorted({r[args.group] for r in rows}) if args.group else [None]
    numeric_x = all(number(r[args.x]) is not None for r in rows)
    fig, axes = plt.subplots(1, len(facets), figsize=(4.5 * len(facets) + 1, 4), squeeze=False)
    for ax, facet in zip(axes[0], facets):
        sel = [r for r in rows if facet is None or r[args.facet] == facet]
        xs = sorted({r[args.x] for r in sel}, key=lambda v: (number(v) is None, number(v) or 0, v))
        width = 0.8 / max(1, len(groups))
        for gi, g in enumerate(groups):
            part = [r for r in sel if g is None or r[args.group] == g]
            if not part:
                continue
            label = f"{args.group}={g}" if g is not None else None
            if numeric_x:
                pts = sorted((number(r[args.x]), number(r[args.y])) for r in part)
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=label)
            else:
                ys = {r[args.x]: number(r[args.y]) for r in part}
                ax.bar([i + gi * width for i in range(len(xs))], [ys.get(x) or 0 for x in xs],
                       width=width, label=label)
                ax.set_xticks([i + width * (len(groups) - 1) / 2 for i in range(len(xs))])
                ax.set_xticklabels([os.path.basename(x) for x in xs], rotation=30, fontsize=7)
        ax.set_xlabel(axis_label(args.x, meta))
        ax.set_ylabel(axis_label(args.y, meta))
        if facet is not None:
            ax.set_title(f"{args.facet}={os.path.basename(facet)}", fontsize=9)
        if args.group:
            ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    target = args.out or os.path.join(args.dir, f"{args.y}_by_{args.x}.png")
    fig.savefig(target, dpi=110)
    print(f"sweep plot: wrote {target}")
    return 0


def main(argv):
    if argv[:1] == ["plot"]:
        ap = argparse.ArgumentParser(prog="sweep.py plot", description="Plot a sweep's results.csv")
        ap.add_argument("dir")
        ap.add_argument("--x", required=True, help="column on the x axis (a config key)")
        ap.add_argument("--y", required=True, help="column on the y axis (a statistic)")
        ap.add_argument("--group", help="one line or bar series per value of this column")
        ap.add_argument("--facet", help="one panel per value of this column")
        ap.add_argument("--out", help="PNG to write (default: DIR/Y_by_X.png)")
        args = ap.parse_args(argv[1:])
        return plot(args)
    ap = argparse.ArgumentParser(prog="sweep.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--out", required=True, help="sweep folder (results.csv, points/)")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=0,
                       help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT)")
    ap.add_argument("--grugsim", default=os.path.join(ROOT, "build", "release", "grugsim"),
                    help="the simulator binary (default: the release build tree's)")
    ap.add_argument("--dry-run", action="store_true", help="list the points and exit")
    ap.add_argument("--force", action="store_true", help="rerun points already done")
    cache = ap.add_mutually_exclusive_group()
    cache.add_argument("--scene-cache", help="compiled-scene cache folder (default: DIR/scene-cache)")
    cache.add_argument("--no-scene-cache", action="store_true", help="compile every point's scene")
    ap.add_argument("--timeout", type=float, default=3600, help="seconds per point (default 3600)")
    args = ap.parse_args(argv)
    if args.workers < 0:
        ap.error("--workers must be positive")
    return sweep(args)


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except SweepError as e:
        sys.exit(f"sweep: error: {e}")
    except KeyboardInterrupt:
        sys.exit(130)
