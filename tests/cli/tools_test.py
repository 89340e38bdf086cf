"""tools_test.py CASE PYTHON TOOLS ARGS...: the study and plot scripts of TOOLS (the project's
tools/ folder) run with PYTHON (the venv that tools/setup.sh makes: it sees matplotlib and
Dask) on small frames. Each case removes its output folder first and checks the script's exit
status, its report and every file it must write (named when missing or empty; figures must be
PNG files).

Cases:
  plot_stats STATS       plot_stats.py on the stats.json of a Cornell run: status 0; in
                         plots/ beside it a series, a breakdown, a histogram and the SIMT
                         function profile, and no figure of an empty histogram
                         (bus.grug.queue_cycles)
  study_quantum BUILD SCENE OUT     both kernels at quanta 1 and 256, 32x32: status 0, the
                         kd-tree table has the row of quantum 256, the figure is written
  study_interleave BUILD SCENE OUT  the same over the interleaving window (4) at the default
                         quantum: status 0, the GrUG table has the q=1 row and the row of 4
  study_frame BUILD SCENE OUT       the frame study, both kernels at grid 128: status 0, the
                         GrUG row agrees 100 % with Embree and the reference, every run
                         passed its checks, the figure is written
  study_secondary BUILD SCENE OUT   the secondary-ray study, both kernels at grid 128, 16x16:
                         status 0, every run passed its checks, the tables have the GrUG row
                         with its second-pass cache figures, the CSV and the figures written
  paper BUILD OUT        paper.py on the Cornell box and the teapot at 16x16 (the teapot timed
                         too): status 0, the report, the CSV files and the figures written, the
                         report says every run completed, Table III has every scene's counts
  sweep_failed_point GRUGSIM SPEC OUT  sweep.py on a spec of two points, one with a bad grid:
                         status 1, the failed point reported with its status 2 and grugsim's
                         message; results.csv has both rows, the failed one with its status and
                         stderr tail
Prints "tools_test: passed" and exits 0, else names the failed check and exits 1."""
import csv
import os
import shutil
import subprocess
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, expect  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def run(python, tools, script, args, status=0):
    """Runs tools/SCRIPT ARGS with `python`, prints its output (stdout and stderr as one
    stream) and returns it; fails unless it exits with `status`."""
    p = subprocess.run([python, os.path.join(tools, script)] + args, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    print(p.stdout)
    if p.returncode != status:
        fail(f"{script} exited {p.returncode}, expected {status}")
    return p.stdout


def check_written(folder, names):
    missing = [n for n in names if not os.path.isfile(os.path.join(folder, n))
               or os.path.getsize(os.path.join(folder, n)) == 0]
    if missing:
        fail(f"missing or empty in {folder}: {', '.join(missing)}")
    for n in names:
        if n.endswith(".png"):
            with open(os.path.join(folder, n), "rb") as f:
                if f.read(len(PNG)) != PNG:
                    fail(f"{n} is not a PNG file")


def case_plot_stats(python, tools, stats):
    plots = os.path.join(os.path.dirname(stats), "plots")
    shutil.rmtree(plots, ignore_errors=True)
    run(python, tools, "plot_stats.py", [stats])
    check_written(plots, [f + ".png" for f in ("series_rays_completed",
                                               "breakdown_firmware_lane_instructions",
                                               "histogram_grug_latency", "simt_functions")])
    if os.path.exists(os.path.join(plots, "histogram_bus_grug_queue_cycles.png")):
        fail("an empty histogram was drawn: histogram_bus_grug_queue_cycles.png")


def case_study_quantum(python, tools, build, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    plot = os.path.join(out, "quantum.png")
    text = run(python, tools, "study_quantum.py",
               ["--build", build, "--scene", scene, "--size", "32", "--quanta", "256",
                "--out", out, "--plot", plot])
    expect(text, r"kdtree kernel, 32x32 rays, timed[\s\S]*^ +256 +[0-9]+ +[-+][0-9.]+%",
           "row of quantum 256 in the kd-tree table")
    check_written(out, ["quantum.png"])


def case_study_interleave(python, tools, build, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    text = run(python, tools, "study_quantum.py",
               ["--build", build, "--scene", scene, "--size", "32", "--vary", "interleave",
                "--quanta", "4", "--out", out])
    expect(text, r"grug kernel, 32x32 rays, timed[\s\S]*^ +interleave .*\n +q=1 .*\n"
           r" +4 +[0-9]+ +[-+][0-9.]+%", "rows of q=1 and of window 4 in the GrUG table")


def case_study_frame(python, tools, build, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    plot = os.path.join(out, "frame.png")
    text = run(python, tools, "study_frame.py",
               ["--build", build, "--scenes", scene, "--size", "32", "--grids", "128",
                "--out", out, "--plot", plot])
    expect(text, r"^cornell_box_grug128 +0 +100\.0000 +100\.0000", "GrUG row agreeing 100 %")
    expect(text, r"every run passed its checks", "line that every run passed its checks")
    check_written(out, ["frame.png"])


def case_study_secondary(python, tools, build, scene, out):
    shutil.rmtree(out, ignore_errors=True)
    text = run(python, tools, "study_secondary.py",
               ["--build", build, "--scenes", scene, "--size", "16", "--grids", "128",
                "--out", out])
    expect(text, r"every run passed its checks", "line that every run passed its checks")
    expect(text, r"^\| cornell_box \| GrUG 128 \| [0-9,]+ \| [0-9,]+ \| [0-9,]+ \| [1-9][0-9,]* \| "
           r"0\.[0-9]+ \|", "GrUG row of the timed table with its second-pass requests")
    check_written(out, ["secondary.md", "secondary.csv", "fig6.png", "fig7.png", "fig10.png"])


def case_paper(python, tools, build, out):
    shutil.rmtree(out, ignore_errors=True)
    text = run(python, tools, "paper.py",
               ["--build", build, "--scenes", "cornell_box.glb", "utah_teapot.glb",
                "--timed-scenes", "utah_teapot.glb", "--size", "16", "--out", out])
    expect(text, r"paper\.py: wrote .*report\.md", "line naming the report")
    check_written(out, ["report.md", "table3.csv", "fig6_instructions.csv", "fig7_rays_300k.csv",
                        "fig8_memory.csv", "fig9_gain_over_memory.csv", "fig10_bandwidth.csv",
                        "timed_cycles.csv", "fig6.png", "fig7.png", "fig8.png", "fig9.png",
                        "fig10.png"])
    with open(os.path.join(out, "report.md"), encoding="utf-8") as f:
        if "Every run completed" not in f.read():
            fail("report.md does not say 'Every run completed'")
    # Table III comes from grugsim scene --json: every scene's figures were read from it.
    with open(os.path.join(out, "table3.csv"), encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != 2:
        fail(f"table3.csv has {len(rows)} rows, expected 2")
    for r in rows:
        for col in ("triangles", "kd depth", "GrUG depth 128", "GrUG depth 512"):
            if not r.get(col, "").isdigit() or int(r[col]) <= 0:
                fail(f"table3.csv: {r.get('our scene')}: {col} is {r.get(col)!r}, expected a "
                     f"positive count (from grugsim scene --json)")


def case_sweep_failed_point(python, tools, grugsim, spec, out):
    shutil.rmtree(out, ignore_errors=True)
    text = run(python, tools, "sweep.py",
               [spec, "--out", out, "--grugsim", grugsim, "--workers", "1"], status=1)
    expect(text, r"FAILED \(status 2\)", "report of the point that failed with status 2")
    expect(text, r"expected 128, 256 or 512, got 100", "grugsim's message for the bad grid")
    expect(text, r"results\.csv: 2 rows, 1 failed", "summary of results.csv")
    check_written(out, ["results.csv"])
    with open(os.path.join(out, "results.csv"), encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != 2:
        fail(f"results.csv has {len(rows)} rows, expected 2")
    failed = [r for r in rows if r.get("status") != "0"]
    if len(failed) != 1 or failed[0]["status"] != "2":
        fail(f"results.csv: statuses {[r.get('status') for r in rows]}, expected one 0, one 2")
    if "got 100" not in failed[0].get("stderr_tail", ""):
        fail("results.csv lacks the failed row's stderr tail ('got 100')")


def main():
    case, python, tools = sys.argv[1:4]
    {"plot_stats": case_plot_stats, "study_quantum": case_study_quantum,
     "study_interleave": case_study_interleave, "study_frame": case_study_frame,
     "study_secondary": case_study_secondary, "paper": case_paper, "sweep_failed_point": case_sweep_failed_point}[case](
         python, tools, *sys.argv[4:])
    print("tools_test: passed")


if __name__ == "__main__":
    main()
