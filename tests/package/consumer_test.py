"""consumer_test.py CASE CMAKE PREFIX SOURCE BUILD [CONFIGURE_ARG...]: a consumer of the
installed package (docs/package.md) configured from SOURCE into BUILD (removed first) with
CMAKE and CONFIGURE_ARGs, built, and run; its output and exit status checked. The configure
and build log goes to BUILD.log and is printed when either fails.

Cases:
  grug_unit_example    examples/grug_unit against PREFIX: the example's own sc_main around
                       grugsim::grug prints the unit's ID and version, the lanes' cells and
                       groups (one outside the cube, one with no group, ERROR 0x3) and passes
  driver_template      firmware/examples/driver_template cross-built with the installed
                       toolchain file and firmware kit, run by PREFIX/bin/grugsim elf: the
                       unit's ID and version, grug_init GRUG_OK, the hash-table cache
Prints "consumer_test: passed" and exits 0, else names the failed check and exits 1."""
import os
import re
import shutil
import subprocess
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail  # noqa: E402

EXPECTED = {
    "grug_unit_example": [
        r"GrUG unit: ID 0x47525547, version 1\.0",
        r"lane 2: p = \(0\.6, 0\.6, 0\.6\) -> cell 0x[0-9a-f]{6}, group 7 ",
        r"lane 5: p = \(2, 0, -0\.5\) -> cell 0x1fe020, group 6 ",
        r"outside the cube",
        r"lane 6: p = \(0, inf, 0\) -> no group",
        r"ERROR 0x3\ngrug_unit_example: passed$",
    ],
    "driver_template": [
        r"GrUG at 0x10020000: ID 0x47525547 'GRUG', version 1\.0\ngrug_init: GRUG_OK\n"
        r"hash-table cache: 65536 bytes, 2 ways, 64-byte lines$",
    ],
}


def configure_and_build(cmake, source, build, args):
    shutil.rmtree(build, ignore_errors=True)
    log_path = build + ".log"
    with open(log_path, "w+", encoding="utf-8") as log:
        for step, cmd in (("configuring", [cmake, "-S", source, "-B", build] + args),
                          ("building", [cmake, "--build", build])):
            status = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
            if status != 0:
                log.seek(0)
                print(log.read())
                fail(f"{step} {os.path.basename(source)} failed (status {status}; log above)")


def main():
    case, cmake, prefix, source, build = sys.argv[1:6]
    configure_and_build(cmake, source, build, sys.argv[6:])
    if case == "grug_unit_example":
        cmd = [os.path.join(build, "grug_unit_example")]
    else:
        cmd = [os.path.join(prefix, "bin", "grugsim"), "elf", os.path.join(build, "driver.elf")]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout)
    if p.returncode != 0:
        fail(f"{' '.join(os.path.basename(c) for c in cmd)} exited {p.returncode}, expected 0")
    at = 0
    for pattern in EXPECTED[case]:
        m = re.compile(pattern, re.M).search(p.stdout, at)
        if not m:
            fail(f"no output matching {pattern!r} (after the lines before it)")
        at = m.end()
    print("consumer_test: passed")


if __name__ == "__main__":
    main()
