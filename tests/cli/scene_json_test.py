"""scene_json_test.py GRUGSIM SCENE OUT: `grugsim scene SCENE --grid 128 --verify --width 32
--height 32 --json OUT` on the Cornell box exits 0 and prints Table III; OUT holds the figures as
stats.json holds a run's (each with its type, value, unit and description): the scene's 36
triangles, the kd-tree's and the grid's depths, the hash table of 128^3 entries, and the
tracers' agreement with Embree on all 1024 rays (the Cornell box agrees on every ray).
Prints "scene_json_test: passed" and exits 0, else names the failed check and exits 1."""
import json
import os
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, expect, run  # noqa: E402


def main():
    grugsim, scene, out = sys.argv[1:4]
    if os.path.exists(out):
        os.remove(out)
    text = run([grugsim, "scene", scene, "--grid", "128", "--verify", "--width", "32",
                "--height", "32", "--json", out])
    expect(text, r"^  Table III +triangles 36 ", "Table III line")
    try:
        with open(out, encoding="utf-8") as f:
            stats = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{out}: {e}")
    for key, s in stats.items():
        if not all(field in s for field in ("type", "value", "unit", "desc")):
            fail(f"{key} lacks a type, value, unit or description: {s}")

    def value(key, unit):
        if key not in stats:
            fail(f"no {key} in {out}")
        if stats[key]["unit"] != unit:
            fail(f"{key} has unit {stats[key]['unit']!r}, expected {unit!r}")
        return stats[key]["value"]

    checks = [("scene.triangles", "count", lambda v: v == 36),
              ("scene.file", "", lambda v: v == scene),
              ("kdtree.depth", "levels", lambda v: v >= 1),
              ("grug.128.depth", "levels", lambda v: v >= 1),
              ("grug.128.hash_bytes", "byte",
               lambda v: v == 128 ** 3 * value("grug.128.hash_entry_bytes", "byte")),
              ("verify.rays", "count", lambda v: v == 1024),
              ("verify.kdtree.agree_fraction", "fraction", lambda v: v == 1.0),
              ("verify.grug.128.agree_fraction", "fraction", lambda v: v == 1.0),
              ("verify.grug.128.disagree", "count", lambda v: v == 0),
              ("verify.grug.128.causes", "count", lambda v: v == {})]
    for key, unit, good in checks:
        v = value(key, unit)
        if not good(v):
            fail(f"{key} is {v!r}")
    print("scene_json_test: passed")


if __name__ == "__main__":
    main()
