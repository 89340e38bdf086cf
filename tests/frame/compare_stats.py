"""compare_stats.py MISS HIT: the stats.json of a `grugsim run` that built its scene and stored
it in the scene cache (MISS) and of the same run that loaded it (HIT) must be identical except
for host times and rates (keys containing "seconds" or "per_second") and the cache counters;
MISS must have stored (scene.cache_stores 1, scene.cache_hits 0), HIT must have hit. Both
stats.json and config.json carry the build's provenance."""
import json
import os
import sys


def load(folder, name):
    with open(os.path.join(folder, name)) as f:
        return json.load(f)


def main():
    miss, hit = (load(d, "stats.json") for d in sys.argv[1:3])
    errors = []
    skip = ("scene.cache_hits", "scene.cache_stores")
    for key in sorted(set(miss) | set(hit)):
        if "seconds" in key or "per_second" in key or key in skip:
            continue
        if miss.get(key) != hit.get(key):
            errors.append(f"{key}: {miss.get(key)} (miss) != {hit.get(key)} (hit)")
    want = {"MISS": (miss, 0, 1), "HIT": (hit, 1, 0)}
    for name, (stats, hits, stores) in want.items():
        got = (stats["scene.cache_hits"]["value"], stats["scene.cache_stores"]["value"])
        if got != (hits, stores):
            errors.append(f"{name}: scene.cache_hits, scene.cache_stores = {got}, "
                          f"expected {(hits, stores)}")
    for folder in sys.argv[1:3]:
        stats = load(folder, "stats.json")
        config = load(folder, "config.json")
        for field in ("version", "commit", "build_type", "binary"):
            entry = stats.get("provenance." + field, {})
            if entry.get("type") != "text" or not entry.get("value"):
                errors.append(f"{folder}/stats.json: no text entry provenance.{field}")
            if not config.get("provenance", {}).get(field):
                errors.append(f"{folder}/config.json: no provenance.{field}")
    for e in errors:
        print(e)
    print("compare_stats: " + ("differences" if errors else "identical apart from host times"))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
