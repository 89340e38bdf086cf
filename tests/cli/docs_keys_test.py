"""docs_keys_test.py GRUGSIM WORKDIR: every configuration key that the docs name exists.

Reads every backticked dotted name in docs/ and README.md whose first part is a configuration
group (run, grug, simt, memory, ...), such as `grug.cache.size`, `--set run.rays=visible` or
`kd.*`, and passes only when each is one of: a key that `grugsim config --list --json` lists
(with the traffic generator `dma` of the docs' examples declared), a
group of such keys, a statistic (or group of statistics) of a functional and a timed run or of
`grugsim scene --json`, or one
of the custom instructions (grug.trav, grug.seto, grug.setd). A name that is none of them is a
doc that promises what the code does not have; each is printed with its file and line."""
import glob
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
INSTRUCTIONS = {"grug.trav", "grug.seto", "grug.setd"}
FILES = (".json", ".png", ".md", ".glb", ".gltf", ".cpp", ".h", ".c", ".txt", ".elf", ".csv",
         ".py", ".sh", ".rdl", ".inc", ".bin")
NAME = re.compile(r"^(?:--set )?([a-z_][a-z0-9_]*(?:\.(?:[a-z0-9_]+|\*))+)(?:=.*)?$")


def prefixes(names):
    return {".".join(n.split(".")[:i]) for n in names for i in range(1, n.count(".") + 1)}


def main():
    grugsim, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    # The docs' traffic-generator examples name one generator, `dma`.
    p = subprocess.run([grugsim, "config", "--list", "--json", "--set", "traffic.generators=dma"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"docs_keys_test: grugsim config --list --json failed: {p.stderr}")
    keys = set(json.loads(p.stdout))
    stats = set()
    for mode, kernel in (("functional", "grug"), ("timed", "grug"), ("timed", "kdtree")):
        out = os.path.join(work, f"{mode}_{kernel}")
        extra = ["--set", "traffic.generators=dma"] if kernel == "kdtree" else []
        subprocess.run([grugsim, "run", "--scene", os.path.join(ROOT, "scenes", "cornell_box.glb"),
                        "--width", "8", "--height", "8", "--mode", mode, "--kernel", kernel,
                        "--out", out] + extra, capture_output=True, check=True)
        with open(os.path.join(out, "stats.json"), encoding="utf-8") as f:
            stats |= set(json.load(f))
    # The figures of `grugsim scene --json` (docs/scene.md) are statistics too.
    scene_json = os.path.join(work, "scene.json")
    subprocess.run([grugsim, "scene", os.path.join(ROOT, "scenes", "cornell_box.glb"), "--grid",
                    "128", "--verify", "--width", "8", "--height", "8", "--json", scene_json],
                   capture_output=True, check=True)
    with open(scene_json, encoding="utf-8") as f:
        stats |= set(json.load(f))
    known = keys | prefixes(keys) | stats | prefixes(stats) | INSTRUCTIONS
    groups = {k.split(".")[0] for k in keys}
    docs = sorted(glob.glob(os.path.join(ROOT, "docs", "**", "*.md"), recursive=True))
    docs.append(os.path.join(ROOT, "README.md"))
    unknown, checked = [], 0
    for doc in docs:
        with open(doc, encoding="utf-8") as f:
            for n, line in enumerate(f, 1):
                for token in re.findall(r"`([^`]+)`", line):
                    m = NAME.match(token.strip())
                    if not m:
                        continue
                    name = m.group(1)
                    if name.split(".")[0] not in groups or name.endswith(FILES):
                        continue
                    checked += 1
                    base = name[:-2] if name.endswith(".*") else name
                    if base not in known:
                        unknown.append(f"{os.path.relpath(doc, ROOT)}:{n}: `{name}`")
    if unknown:
        print("docs_keys_test: these names are neither config keys, statistics nor instructions:")
        print("\n".join(f"  {u}" for u in unknown))
        sys.exit(1)
    print(f"docs_keys_test: passed: {checked} names in {len(docs)} files, all known "
          f"({len(keys)} keys, {len(stats)} statistics)")


if __name__ == "__main__":
    main()
