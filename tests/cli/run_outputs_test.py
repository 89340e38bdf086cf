"""run_outputs_test.py CASE GRUGSIM SCENE OUT [FIRMWARE]: the output folder of `grugsim run`,
also when the run or one of its outputs fails (docs/cli.md: the outputs are written whenever
they can be). Each case removes OUT first, checks grugsim's exit status and its report, and
names every output file that is missing or empty.

Cases:
  writes_results         a 64x64 frame at grid 128: status 0; image.png, stats.json,
                         config.json, agreement.json written; stats.json has
                         embree.agree_fraction, config.json the grid 128
  output_write_failure   OUT/image.png is a folder: status 1, an error naming image.png, the
                         other outputs named as written and written, "1 of the outputs not
                         written: image.png"
  watchdog FIRMWARE      a frame firmware that never ends, under the default watchdog
                         (run.max_cycles 10 M + 20 k per ray): status 3, the report names the
                         watchdog and the cycle 11280000, every output written
  sigint FIRMWARE        the same firmware without a watchdog, SIGINT once config.json exists:
                         status 130, the report names SIGINT, every output written
Prints "run_outputs_test: passed" and exits 0, else names the failed check and exits 1."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, run, expect, check_written  # noqa: E402

FRAME = ["--width", "8", "--height", "8", "--grid", "128"]
OUTPUTS = ["config.json", "image.png", "stats.json", "agreement.json", "reference.json"]
CONFIG_WAIT = 60  # seconds for config.json to appear before SIGINT (the run has started)
SIGINT_WAIT = 60  # seconds for grugsim to stop after SIGINT


def load(out, name):
    with open(os.path.join(out, name), encoding="utf-8") as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            fail(f"{name} is not valid JSON: {e}")


def case_writes_results(grugsim, scene, out):
    run([grugsim, "run", "--scene", scene, "--width", "64", "--height", "64", "--grid", "128",
         "--out", out], 0)
    check_written(out, ["image.png", "stats.json", "config.json", "agreement.json"])
    if "embree.agree_fraction" not in load(out, "stats.json"):
        fail("stats.json has no embree.agree_fraction")
    grid = load(out, "config.json").get("run", {}).get("grid")
    if grid != 128:
        fail(f"config.json has run.grid {grid!r}, expected 128")


def case_output_write_failure(grugsim, scene, out):
    os.makedirs(os.path.join(out, "image.png"))
    text = run([grugsim, "run", "--scene", scene] + FRAME + ["--out", out], 1)
    expect(text, r"grugsim run: error: .*/image\.png not written: ", "error naming image.png")
    expect(text, r"wrote +.*/\{config\.json, agreement\.json, reference\.json, stats\.json\}",
           "line naming the outputs written")
    expect(text, r"1 of the outputs not written: image\.png", "count of the outputs not written")
    check_written(out, [n for n in OUTPUTS if n != "image.png"])


def case_watchdog(grugsim, scene, out, firmware):
    text = run([grugsim, "run", "--scene", scene] + FRAME
               + ["--set", f"run.firmware={firmware}", "--out", out], 3)
    expect(text, r"the frame did not complete: fault: host hart 0: watchdog at 0x[0-9a-f]{8} "
           r"\(main[^)]*\).*the watchdog run\.max_cycles = 11280000 stopped the frame before "
           r"the host program exited; simulated cycle 11280000, 0 rays done",
           "report of the watchdog")
    check_written(out, OUTPUTS)


def case_sigint(grugsim, scene, out, firmware):
    os.makedirs(out)
    log_path = out + ".log"
    config = os.path.join(out, "config.json")
    with open(log_path, "w", encoding="utf-8") as log:
        p = subprocess.Popen([grugsim, "run", "--scene", scene] + FRAME
                             + ["--set", f"run.firmware={firmware}", "--set", "run.max_cycles=0",
                                "--out", out], stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + CONFIG_WAIT
        while not (os.path.isfile(config) and os.path.getsize(config) > 0):
            if p.poll() is not None:
                fail(f"grugsim run exited {p.returncode} before SIGINT")
            if time.monotonic() > deadline:
                p.kill()
                p.wait()
                fail(f"no config.json after {CONFIG_WAIT} s: the run did not start")
            time.sleep(0.1)
        time.sleep(1)  # into the simulation
        if p.poll() is not None:
            fail(f"grugsim run exited {p.returncode} by itself, before SIGINT")
        p.send_signal(signal.SIGINT)
        try:
            status = p.wait(timeout=SIGINT_WAIT)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            fail(f"grugsim run still running {SIGINT_WAIT} s after SIGINT")
    with open(log_path, encoding="utf-8") as f:
        text = f.read()
    print(text)
    if status != 130:
        fail(f"grugsim run exited {status} after SIGINT, expected 130")
    expect(text, r"the frame did not complete: fault: host hart 0: interrupted at 0x[0-9a-f]{8} "
           r".*stopped by SIGINT; simulated cycle [0-9]+", "report of the interrupt")
    check_written(out, OUTPUTS)


def main():
    case, grugsim, scene, out = sys.argv[1:5]
    shutil.rmtree(out, ignore_errors=True)
    {"writes_results": case_writes_results, "output_write_failure": case_output_write_failure,
     "watchdog": case_watchdog, "sigint": case_sigint}[case](grugsim, scene, out, *sys.argv[5:])
    print("run_outputs_test: passed")


if __name__ == "__main__":
    main()
