"""log_test.py CASE GRUGSIM ARGS...: the log files of grugsim, written and read back.

Cases:
  log_file SCENE LOG OUT   grugsim run --log-file LOG on an 8x8 frame: status 0, the run's
                           summary on the console without a debug line, and LOG has the debug
                           lines (--log-file gets every line down to debug)
  register_log ELF LOG     grugsim elf with log.registers=sim_control on the bus-error test ELF:
                           status 0; LOG has the write to sim-control's read-only ID register
                           and its byte read with their error responses, the good read with OK,
                           and no line of another block (docs/trace.md)
Prints "log_test: passed" and exits 0, else names the failed check and exits 1."""
import os
import re
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, run  # noqa: E402


def read_lines(path):
    if not os.path.isfile(path):
        fail(f"no log file {path}")
    with open(path, encoding="utf-8") as f:
        return f.read().splitlines()


def case_log_file(grugsim, scene, log, out):
    if os.path.exists(log):
        os.remove(log)
    text = run([grugsim, "run", "--log-file", log, "--scene", scene, "--width", "8",
                "--height", "8", "--out", out])
    if not re.search(r"^ *agreement with Embree +100\.0000%", text, re.M):
        fail("no summary line 'agreement with Embree 100.0000%' on the console")
    if re.search(r"^\[debug\]", text, re.M):
        fail("debug lines on the console (they belong in the log file only)")
    debug = [line for line in read_lines(log) if line.startswith("[debug]")]
    if not debug:
        fail(f"no [debug] line in {log}")
    print(f"log_test: log file: {len(debug)} debug lines")


def case_register_log(grugsim, elf, log):
    if os.path.exists(log):
        os.remove(log)
    run([grugsim, "elf", "--set", "log.registers=sim_control", "--set",
         f"log.registers_file={log}", elf])
    lines = read_lines(log)
    print("\n".join(lines))
    for want in (" host sim_control write ID@0x000 0x00000001 TLM_COMMAND_ERROR_RESPONSE "
                 "(read-only register)",
                 " host sim_control read ID@0x000 (1 byte) TLM_BURST_ERROR_RESPONSE "
                 "(only aligned 32-bit accesses)",
                 " host sim_control read ID@0x000 0x53494d43 OK"):
        if not any(line.endswith(want) for line in lines):
            fail(f"no line ending {want!r} in {log}")
    others = [line for line in lines
              if re.search(r" (uart|grug|simt|irq_controller) (read|write) ", line)]
    if others:
        fail(f"lines of unselected blocks in {log}: {others[:3]}")


def main():
    case, grugsim = sys.argv[1:3]
    {"log_file": case_log_file, "register_log": case_register_log}[case](grugsim, *sys.argv[3:])
    print("log_test: passed")


if __name__ == "__main__":
    main()
