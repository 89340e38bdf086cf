"""frame_run_test.py CASE GRUGSIM ARGS...: frames of `grugsim run` end to end, each checked
with grugsim's exit status, its summary and the files it writes (docs/frame.md).

Cases:
  view SCENE KERNEL OUT   an interior scene's default view (scenes/views.json) at 64x64: status
                          0, the camera from the view table, every ray matching the native
                          reference
  kd_keys SCENE OUT       kd.max_depth=4 on the teapot: status 0 and a depth-4 tree in
                          stats.json; kd.max_depth=61: status 2 and the message naming the key
                          and its range, nothing traced
  morton SCENE OUT        run.cell_order=morton: status 0, every ray matching the reference,
                          config.json has the order
  coincident GENERATOR KERNEL OUT  a flat scene with 20,000 exact copies of one of its
                          triangles (GENERATOR writes it): status 0, 20002 triangles, every ray
                          agreeing with Embree (the copies by a tie) and with the reference,
                          scene.triangles_duplicate 20000
  scene_cache_hit SCENE OUT  the same run on an empty scene cache (a miss that stores) and
                          again (a hit); both stats.json identical apart from host times and the
                          cache counters (compare_stats.py); the second config.json accepted
                          as --config (a hit again)
  scene_cache_concurrent SCENE OUT  two runs started at once on an empty cache folder: both
                          status 0, one entry in the folder; a third run hits it
Prints "frame_run_test: passed" and exits 0, else names the failed check and exits 1."""
import json
import os
import shutil
import subprocess
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, run, expect  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
MATCH_REFERENCE = r"match with native reference +100\.0000%"


def load(path):
    if not os.path.isfile(path):
        fail(f"{path} was not written")
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def stat(path, key):
    stats = load(path)
    if key not in stats:
        fail(f"{path} has no statistic {key}")
    return stats[key]["value"]


def case_view(grugsim, scene, kernel, out):
    text = run([grugsim, "run", "--scene", scene, "--kernel", kernel, "--grid", "128",
                "--width", "64", "--height", "64", "--out", out])
    if "(view table camera)" not in text:
        fail("the camera is not the view table's ('(view table camera)')")
    expect(text, MATCH_REFERENCE, "full match with the native reference")


def case_kd_keys(grugsim, scene, out):
    run([grugsim, "run", "--scene", scene, "--kernel", "kdtree", "--width", "32", "--height",
         "32", "--set", "kd.max_depth=4", "--out", out])
    depth = stat(os.path.join(out, "stats.json"), "scene.kdtree_depth")
    if depth != 4:
        fail(f"kd.max_depth=4 gave a tree of depth {depth}")
    bad = out + "_bad"
    shutil.rmtree(bad, ignore_errors=True)
    text = run([grugsim, "run", "--set", "kd.max_depth=61", "--out", bad], 2)
    if "config key 'kd.max_depth': expected -1 or 0..60, got 61" not in text:
        fail("no message naming kd.max_depth and its range")
    if os.path.exists(os.path.join(bad, "stats.json")):
        fail("the run with kd.max_depth=61 wrote stats.json: it traced")


def case_morton(grugsim, scene, out):
    text = run([grugsim, "run", "--scene", scene, "--grid", "128", "--width", "64", "--height",
                "64", "--set", "run.cell_order=morton", "--out", out])
    expect(text, MATCH_REFERENCE, "full match with the native reference")
    order = load(os.path.join(out, "config.json")).get("run", {}).get("cell_order")
    if order != "morton":
        fail(f"config.json has run.cell_order {order!r}, expected 'morton'")


def case_coincident(grugsim, generator, kernel, out):
    os.makedirs(out, exist_ok=True)
    scene = os.path.join(out, "coincident.gltf")
    run([sys.executable, generator, scene, "20000"])
    text = run([grugsim, "run", "--scene", scene, "--kernel", kernel, "--width", "64",
                "--height", "64", "--camera-pos", "0.3,2,3", "--camera-target", "0,0,0",
                "--out", out])
    expect(text, r"^ *triangles +20002$", "scene line of 20002 triangles")
    expect(text, r"agreement with Embree +100\.0000% \(0 disagree, [1-9][0-9]* ties\)\n"
           r" *match with native reference +100\.0000%", "full agreement, by ties, and match")
    duplicates = stat(os.path.join(out, "stats.json"), "scene.triangles_duplicate")
    if duplicates != 20000:
        fail(f"scene.triangles_duplicate is {duplicates}, not 20000")


def cached_run(grugsim, scene, cache, out, kernel):
    """A 32x32 run of SCENE with the scene cache CACHE; `kernel` is ["--grid", "128"] or
    ["--kernel", "kdtree"] (as each test always had)."""
    return ([grugsim, "run", "--scene", scene] + kernel
            + ["--width", "32", "--height", "32", "--scene-cache", cache, "--out", out])


def case_scene_cache_hit(grugsim, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    cache = os.path.join(out, "cache")
    a, b, c = (os.path.join(out, n) for n in "abc")
    grid = ["--grid", "128"]
    expect(run(cached_run(grugsim, scene, cache, a, grid)),
           r"^scene cache: miss, stored .*\.grugscene$", "miss that stores (first run)")
    expect(run(cached_run(grugsim, scene, cache, b, grid)), r"^scene cache: hit .*\.grugscene$",
           "hit (second run)")
    text = run([sys.executable, os.path.join(HERE, "compare_stats.py"), a, b])
    expect(text, r"^compare_stats: identical apart from host times$", "identical statistics")
    text = run([grugsim, "run", "--config", os.path.join(b, "config.json"), "--out", c])
    expect(text, r"^scene cache: hit ", "hit (run from the second config.json)")


def case_scene_cache_concurrent(grugsim, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    cache = os.path.join(out, "cache")
    kdtree = ["--kernel", "kdtree"]
    os.makedirs(out)
    runs = []
    for name in "ab":
        log = open(os.path.join(out, name + ".log"), "w+", encoding="utf-8")
        cmd = cached_run(grugsim, scene, cache, os.path.join(out, name), kdtree)
        runs.append((name, log, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)))
    for name, log, p in runs:
        status = p.wait()
        log.seek(0)
        print(log.read())
        log.close()
        if status != 0:
            fail(f"concurrent run {name} exited {status}, expected 0")
    entries = os.listdir(cache) if os.path.isdir(cache) else []
    if len(entries) != 1:
        fail(f"{len(entries)} entries in the cache folder, expected 1: {entries}")
    expect(run(cached_run(grugsim, scene, cache, os.path.join(out, "c"), kdtree)),
           r"^scene cache: hit .*\.grugscene$", "hit (third run)")


def main():
    case, grugsim = sys.argv[1:3]
    {"view": case_view, "kd_keys": case_kd_keys, "morton": case_morton,
     "coincident": case_coincident, "scene_cache_hit": case_scene_cache_hit,
     "scene_cache_concurrent": case_scene_cache_concurrent}[case](grugsim, *sys.argv[3:])
    print("frame_run_test: passed")


if __name__ == "__main__":
    main()
