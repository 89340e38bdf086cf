"""elf_test.py CASE GRUGSIM ARGS...: the files `grugsim elf` writes (--trace, --dump) and an
ELF it must refuse, each checked with grugsim's exit status and output.

Cases:
  trace ELF TRACE          --trace with --max-instructions 1000 on a program that never ends:
                           status 3 (the instruction limit), one line per retired instruction
                           numbered 1 to 1000, the last line the limit's
  dump HOST_ELF LINUX_ELF OUT  --dump fpv_records:1204224 of the host core's differential
                           vectors: status 0, 1204224 bytes, byte for byte those that
                           qemu-riscv32 prints for the Linux build of the same program
                           (tests/cpu/test_fp_reference.cpp compares them record by record)
  dump_after_fault ELF DUMP  --dump main:8 of a program with a load fault: status 3, the
                           fault reported, and the dump still written (8 bytes)
  truncated_section_headers ELF CUT  a copy of ELF cut 20 bytes short, inside its section
                           header table: status 2 and an error naming the file, the table's
                           offset and size (as the ELF header has them) and the file's size
Prints "elf_test: passed" and exits 0, else names the failed check and exits 1."""
import os
import re
import shutil
import struct
import subprocess
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, run  # noqa: E402

LIMIT = 1000
FPV_BYTES = 1204224


def remove(*paths):
    for path in paths:
        if os.path.exists(path):
            os.remove(path)


def size(path):
    if not os.path.isfile(path):
        fail(f"{path} was not written")
    return os.path.getsize(path)


def case_trace(grugsim, elf, trace):
    remove(trace)
    text = run([grugsim, "elf", "--trace", trace, "--max-instructions", str(LIMIT), elf], 3)
    if f"runaway: {LIMIT} instructions" not in text:
        fail(f"no report of the instruction limit ('runaway: {LIMIT} instructions')")
    size(trace)
    with open(trace, encoding="utf-8") as f:
        lines = f.read().splitlines()
    retired = [int(m.group(1)) for line in lines
               for m in [re.match(r" *([0-9]+) 0x[0-9a-f]{8} \(0x[0-9a-f]{8}\) ", line)] if m]
    if len(retired) != LIMIT:
        fail(f"{len(retired)} instruction lines in the trace, expected {LIMIT}")
    if retired != list(range(1, LIMIT + 1)):
        fail(f"the instruction lines are not numbered 1 to {LIMIT} in order")
    if not lines[-1:] or not re.fullmatch(
            r"# instruction limit reached at 0x[0-9a-f]{8}: the run stops", lines[-1]):
        fail(f"the trace's last line is not the limit's: {lines[-1:]}")


def case_dump(grugsim, host_elf, linux_elf, out):
    qemu = shutil.which("qemu-riscv32")
    if qemu is None:
        fail("qemu-riscv32 is not on PATH (tools/setup.sh installs qemu-user)")
    host = os.path.join(out, "fp_vectors_host.bin")
    reference = os.path.join(out, "fp_vectors_qemu.bin")
    remove(host, reference)
    run([grugsim, "elf", "--dump", f"fpv_records:{FPV_BYTES}={host}", host_elf], 0)
    with open(reference, "wb") as f:
        p = subprocess.run([qemu, linux_elf], stdout=f)
    if p.returncode != 0:
        fail(f"qemu-riscv32 {os.path.basename(linux_elf)} exited {p.returncode}")
    if size(host) != FPV_BYTES:
        fail(f"the dump has {size(host)} bytes, expected {FPV_BYTES}")
    with open(host, "rb") as f:
        got = f.read()
    with open(reference, "rb") as f:
        want = f.read()
    if got != want:
        at = next((i for i, (a, b) in enumerate(zip(got, want)) if a != b), min(len(got),
                                                                                 len(want)))
        fail(f"the dump differs from QEMU's ({len(want)} bytes) first at byte {at}")
    print(f"elf_test: {FPV_BYTES} bytes, identical to QEMU's")


def case_dump_after_fault(grugsim, elf, dump):
    remove(dump)
    text = run([grugsim, "elf", "--dump", f"main:8={dump}", elf], 3)
    if not re.search(r"fault: host hart 0: load access fault at 0x[0-9a-f]{8} ", text):
        fail("no report of the load fault ('fault: host hart 0: load access fault at ...')")
    if size(dump) != 8:
        fail(f"the dump has {size(dump)} bytes, expected 8")


def case_truncated_section_headers(grugsim, elf, cut):
    with open(elf, "rb") as f:
        data = f.read()
    with open(cut, "wb") as f:
        f.write(data[:-20])
    shoff, = struct.unpack_from("<I", data, 0x20)  # ELF32: e_shoff, e_shentsize, e_shnum
    shentsize, shnum = struct.unpack_from("<HH", data, 0x2e)
    text = run([grugsim, "elf", cut], 2)
    want = (f"{os.path.basename(cut)}: e_shoff 0x{shoff:x} + {shnum} section headers of "
            f"{shentsize} bytes run past the end of the file ({len(data) - 20} bytes): truncated")
    if shentsize != 40:
        fail(f"{elf}: e_shentsize {shentsize}, expected 40 (ELF32)")
    if not re.search(r"^grugsim: error: .*" + re.escape(want) + "$", text, re.M):
        fail(f"no error line ending {want!r}")
    if "hello 42" in text:
        fail("the truncated program ran (it printed 'hello 42')")


def main():
    case, grugsim = sys.argv[1:3]
    {"trace": case_trace, "dump": case_dump, "dump_after_fault": case_dump_after_fault,
     "truncated_section_headers": case_truncated_section_headers}[case](grugsim, *sys.argv[3:])
    print("elf_test: passed")


if __name__ == "__main__":
    main()
