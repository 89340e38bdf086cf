"""What the command-line test scripts share (docs/cli.md, "How the command-line tests are
written"): fail() names the failed check after the script's name and exits 1; run() runs a
command, prints its output and checks its exit status; expect() and check_written() check an
output and a folder."""
import os
import re
import subprocess
import sys

NAME = os.path.splitext(os.path.basename(sys.argv[0]))[0]


def fail(msg):
    print(f"{NAME}: FAILED: {msg}")
    sys.exit(1)


def run(cmd, status=0):
    """Runs `cmd`, prints its output (stdout and stderr as one stream) and returns it; fails
    unless it exits with `status`."""
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    except OSError as e:
        fail(f"cannot run {cmd[0]}: {e}")
    print(p.stdout)
    if p.returncode != status:
        fail(f"{os.path.basename(cmd[0])} {cmd[1]} exited {p.returncode}, expected {status}")
    return p.stdout


def expect(text, pattern, what):
    """Fails unless a line of `text` matches the regular expression `pattern`."""
    if not re.search(pattern, text, re.M):
        fail(f"no {what} in the output (no line matching {pattern!r})")


def check_written(folder, names):
    """Fails naming every file of `names` that is missing or empty in `folder`."""
    missing = [n for n in names if not os.path.isfile(os.path.join(folder, n))
               or os.path.getsize(os.path.join(folder, n)) == 0]
    if missing:
        fail(f"missing or empty in {folder}: {', '.join(missing)}")
