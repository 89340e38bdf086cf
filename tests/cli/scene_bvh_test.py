"""scene_bvh_test.py CASE GRUGSIM SCENE WORKDIR: `grugsim scene SCENE --grid 128 --verify --width
32 --height 32 --json WORKDIR/CASE.json` with the BVH baseline and GrUG's BVH group subtrees
(--subtree), on the Cornell box, which every tracer agrees with Embree on (all 1024 rays).

Cases:
  both      --subtree both: exits 0; prints the BVH's figures, its agreement and GrUG+BVH's
            beside GrUG's, and Table III with both; the JSON holds bvh.* (the BVH of the 14
            triangles left after 8 degenerate ones and 14 duplicates, its memory 32 bytes a node
            and 4 an id), verify.bvh.*, grug_bvh.128.* (the same groups and hash table as
            grug.128.*, its memory image too) and verify.grug_bvh.*, and every kd and GrUG key as
            before
  bvh_only  --subtree bvh: GrUG with BVH subtrees only, so no grug.128.* and no
            verify.grug.* keys, and Table III names GrUG+BVH alone
Prints "scene_bvh_test: passed" and exits 0, else names the failed check and exits 1."""
import json
import os
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, expect, run  # noqa: E402


def scene_json(grugsim, scene, out, subtree):
    """Runs grugsim scene with --subtree `subtree`; returns its output and the JSON figures."""
    if os.path.exists(out):
        os.remove(out)
    text = run([grugsim, "scene", scene, "--grid", "128", "--verify", "--width", "32", "--height",
                "32", "--subtree", subtree, "--json", out])
    try:
        with open(out, encoding="utf-8") as f:
            stats = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{out}: {e}")
    for key, s in stats.items():
        if not all(field in s for field in ("type", "value", "unit", "desc")):
            fail(f"{key} lacks a type, value, unit or description: {s}")
    return text, stats


def value(stats, key, unit):
    if key not in stats:
        fail(f"no {key} in the JSON file")
    if stats[key]["unit"] != unit:
        fail(f"{key} has unit {stats[key]['unit']!r}, expected {unit!r}")
    return stats[key]["value"]


def check(stats, checks):
    for key, unit, good in checks:
        v = value(stats, key, unit)
        if not good(v):
            fail(f"{key} is {v!r}")


def agrees_everywhere(stats, prefix):
    """verify.PREFIX: every ray agrees with Embree."""
    check(stats, [(f"{prefix}.agree_fraction", "fraction", lambda v: v == 1.0),
                  (f"{prefix}.disagree", "count", lambda v: v == 0),
                  (f"{prefix}.causes", "count", lambda v: v == {})])


def case_both(grugsim, scene, out):
    text, stats = scene_json(grugsim, scene, out, "both")
    expect(text, r"^  bvh +depth \d+, \d+ nodes \(\d+ inner, \d+ leaves\), 14 refs, ", "BVH line")
    expect(text, r"^  verify bvh +1024 of 1024 rays agree with Embree \(100\.0000%", "BVH verify")
    expect(text, r"^  verify grug128 1024 of 1024 rays agree", "GrUG verify")
    expect(text, r"^  verify grug_bvh128 1024 of 1024 rays agree with Embree \(100\.0000%",
           "GrUG+BVH verify")
    expect(text, r"^  Table III +triangles 36 +kd-tree depth \d+ +GrUG 128 depth \d+ \(\d+ groups\)"
           r" +GrUG\+BVH 128 depth \d+ \(\d+ groups\)$", "Table III with both subtrees")
    nodes = value(stats, "bvh.nodes", "count")
    check(stats, [("bvh.depth", "levels", lambda v: v >= 1),
                  ("bvh.references", "count", lambda v: v == 14),
                  ("bvh.leaves", "count", lambda v: v == (nodes + 1) // 2),
                  ("bvh.largest_leaf", "count", lambda v: 1 <= v <= 16),
                  ("bvh.sah_cost", "cost", lambda v: v > 0),
                  ("bvh.build_seconds", "s", lambda v: v >= 0),
                  ("bvh.memory_bytes", "byte", lambda v: v == 32 * nodes + 4 * 14),
                  ("grug_bvh.128.groups", "count",
                   lambda v: v == value(stats, "grug.128.groups", "count")),
                  ("grug_bvh.128.hash_bytes", "byte",
                   lambda v: v == value(stats, "grug.128.hash_bytes", "byte")),
                  ("grug_bvh.128.depth", "levels", lambda v: v >= 0),
                  ("grug_bvh.128.subtree_bytes", "byte",
                   lambda v: v == 32 * value(stats, "grug_bvh.128.nodes", "count")
                   + 4 * value(stats, "grug_bvh.128.references", "count")),
                  ("verify.grug_bvh.agree_fraction", "fraction", lambda v: v == 1.0),
                  ("verify.grug.agree_fraction", "fraction", lambda v: v == 1.0),
                  ("kdtree.depth", "levels", lambda v: v >= 1),
                  ("grug.128.image_bytes", "byte", lambda v: v > 0),
                  ("grug_bvh.128.image_bytes", "byte", lambda v: v > 0)])
    for prefix in ("verify.bvh", "verify.grug_bvh.128", "verify.kdtree", "verify.grug.128"):
        agrees_everywhere(stats, prefix)


def case_bvh_only(grugsim, scene, out):
    text, stats = scene_json(grugsim, scene, out, "bvh")
    expect(text, r"^  Table III +triangles 36 +kd-tree depth \d+ +GrUG\+BVH 128 depth \d+ "
           r"\(\d+ groups\)$", "Table III with GrUG+BVH alone")
    agrees_everywhere(stats, "verify.grug_bvh.128")
    agrees_everywhere(stats, "verify.bvh")
    extra = sorted(k for k in stats if k.startswith(("grug.", "verify.grug.")))
    if extra:
        fail(f"GrUG with kd subtrees was not asked for, yet the JSON has {', '.join(extra)}")


def main():
    case, grugsim, scene, work = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, f"{case}.json")
    {"both": lambda: case_both(grugsim, scene, out),
     "bvh_only": lambda: case_bvh_only(grugsim, scene, out)}[case]()
    print("scene_bvh_test: passed")


if __name__ == "__main__":
    main()
