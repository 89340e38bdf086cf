"""gdb_test.py CASE GRUGSIM ELF [ARGS...]: the host core's GDB stub (docs/gdb.md) end to end.

Each case starts one grugsim with --gdb on a free port (chosen here, retried when another
process takes it first), drives it with Debian's gdb-multiarch in batch mode (or, for what a
batch session cannot do, such as Ctrl-C, with a raw RSP client), and passes only when both
exit statuses and both outputs are what they must be. Prints "gdb_test: passed" at the end.

Cases:
  session ELF   break, registers (x, pc, f, CSRs), memory, next/step/stepi, set var, a
                hardware watchpoint, a second breakpoint, continue to the exit
                (status 20 with --pass-exit-code)
  fault ELF     a load fault stops the program under the debugger (SIGSEGV); continuing
                ends the run with it (status 3)
  detach ELF    break, continue, detach: the run goes on to its own exit (15)
  kill_run SCENE OUT  grugsim run killed by the debugger before its first instruction: an
                incomplete run (status 3) that still writes its outputs to OUT
  rsp ELF       raw protocol on a program that never ends: qSupported, target.xml, g, p, P,
                m/M/X, Z/z, vCont;s, c then Ctrl-C (T02), then a disconnect without detach:
                the run goes on (warning) until its instruction limit (status 3)
  run_interrupt SCENE OUT  Ctrl-C while grugsim run's host program sleeps in wfi: the core
                stops in the SIMT driver's wait, the warps are read-only threads (qfThreadInfo,
                qThreadExtraInfo, Hg, T, p, g; P and G refused); continued, the frame
                completes with every model statistic equal to a run without a debugger
  simt_threads SCENE OUT  grugsim run at a breakpoint in simt_wait: info threads lists the
                SIMT warps; one's registers, pc and backtrace; the frame completes
  port_in_use ELF  a port another socket holds: an error naming it before the run (status 2)
"""
import os
import re
import select
import shutil
import socket
import subprocess
import sys
import time

GDB = shutil.which("gdb-multiarch")
TIMEOUT = 60


def fail(msg, *outputs):
    for name, text in outputs:
        print(f"----- {name} -----\n{text}")
    sys.exit(f"gdb_test: FAILED: {msg}")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_grugsim(cmd):
    """Starts `cmd` (with --gdb PORT added) and waits for its listening line. Returns the
    process, the port and the stderr text so far."""
    for _ in range(5):
        port = free_port()
        p = subprocess.Popen(cmd + ["--gdb", str(port)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        err = ""
        deadline = time.time() + TIMEOUT
        while time.time() < deadline:
            r, _, _ = select.select([p.stderr], [], [], 1.0)
            if not r:
                if p.poll() is not None:
                    break
                continue
            line = p.stderr.readline()
            if not line:
                break
            err += line
            if "listening on" in line:
                return p, port, err
        out, rest = p.communicate(timeout=TIMEOUT)
        err += rest
        if "Address already in use" in err:
            continue  # another process took the port meanwhile: another one
        fail("grugsim did not start listening", ("grugsim stdout", out), ("grugsim stderr", err))
    fail("no free port after 5 tries")


def finish_grugsim(p, err):
    try:
        out, rest = p.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        p.kill()
        out, rest = p.communicate()
        fail("grugsim did not end", ("grugsim stdout", out), ("grugsim stderr", err + rest))
    return p.returncode, out, err + rest


def run_gdb(elf, port, commands):
    args = [GDB, "-nx", "-batch", "-ex", "set pagination off", "-ex", "set confirm off",
            "-ex", "set architecture riscv:rv32", "-ex", f"file {elf}" if elf else "echo",
            "-ex", f"target remote 127.0.0.1:{port}"]
    for c in commands:
        args += ["-ex", c]
    p = subprocess.run(args, capture_output=True, text=True, timeout=TIMEOUT)
    return p.returncode, p.stdout + p.stderr


def expect(text, patterns, what, outputs):
    for pat in patterns:
        if not re.search(pat, text, re.M):
            fail(f"{what} lacks /{pat}/", *outputs)


def gdb_case(cmd, elf, commands, want_status, gdb_patterns, sim_patterns):
    p, port, err = start_grugsim(cmd)
    gdb_status, gdb_out = run_gdb(elf, port, commands)
    status, out, err = finish_grugsim(p, err)
    outputs = [("gdb", gdb_out), ("grugsim stdout", out), ("grugsim stderr", err)]
    if gdb_status != 0:
        fail(f"gdb exited {gdb_status}", *outputs)
    if status != want_status:
        fail(f"grugsim exited {status}, expected {want_status}", *outputs)
    expect(gdb_out, gdb_patterns, "gdb's output", outputs)
    expect(out + err, sim_patterns, "grugsim's output", outputs)
    if re.search(r"^(warning: )?(Cannot|Could not|Remote failure)", gdb_out, re.M):
        fail("gdb reported an error", *outputs)
    print(gdb_out)
    print(out + err)


def case_session(grugsim, elf):
    commands = [
        "break main", "continue",
        "step",  # into accumulate(5)
        "p $pc", "p $a0", "info registers", "p $fa0", "p $ft0", "p/x $mstatus", "p $fcsr",
        "p/x $misa", "set var $t0 = 0x1234", "p/x $t0", "x/4wx &counter",
        "next", "next", "stepi", "info line *$pc",
        "watch counter", "continue", "continue", "delete",
        "break scaled", "continue", "p v", "set var scale = 2.0", "p scale",
        "p/x *(unsigned int *)0x10000000", "delete",
        "rwatch scale", "continue", "delete", "awatch result", "continue", "continue", "delete",
        "continue",
    ]
    gdb_case([grugsim, "elf", elf, "--gdb-wait", "--pass-exit-code"], elf, commands, 20,
             [r"^Breakpoint 1, main \(\) at .*gdb_target\.c:\d+",
              r"^accumulate \(n=5\) at .*gdb_target\.c:\d+",
              r"^\$1 = \(void \(\*\)\(\)\) 0x800[0-9a-f]{5} <accumulate\+\d+>",
              r"^\$2 = 5$",
              r"^ra\s+0x800[0-9a-f]{5}\s+0x800[0-9a-f]{5} <main\+\d+>",
              r"^sp\s+0x[0-9a-f]+\s+0x[0-9a-f]+$",
              r"^a0\s+0x5\s+5$",
              r"^pc\s+0x800[0-9a-f]{5}\s+0x800[0-9a-f]{5} <accumulate\+\d+>",
              r"^\$3 = -?[0-9.e+-]+|^\$3 = \{float = ",
              r"^\$5 = 0x[0-9a-f]*[2-7][0-9a-f]{3}$",  # mstatus.FS on (the runtime enables F)
              r"^\$7 = 0x40001120$",  # misa: RV32 I M F
              r"^\$8 = 0x1234$",
              r"^0x800[0-9a-f]{5} <counter>:\s+0x00000000\s+0x[0-9a-f]{8}",
              r"^Hardware watchpoint 2: counter$",
              r"(?s)Hardware watchpoint 2: counter\s+Old value = 0\s+New value = 1\s",
              r"(?s)Old value = 1\s+New value = 3\s",
              r"^Breakpoint 3, scaled \(v=10\) at .*gdb_target\.c:\d+",
              r"^\$\d+ = 10$", r"^\$\d+ = 2$",
              r"^\$\d+ = 0x53494d43$",  # sim-control's ID ('SIMC') through the bus's debug path
              r"(?s)Hardware read watchpoint 4: scale\s+Value = 2\s",
              r"(?s)Hardware access \(read/write\) watchpoint 5: result\s+Old value = 0\s+"
              r"New value = 20\s",
              r"(?s)Hardware access \(read/write\) watchpoint 5: result\s+Value = 20\s",
              r"^\[Inferior 1 \(Remote target\) exited with code 024\]$"],
             [r"^gdb_target: result 20$", r"listening on 127\.0\.0\.1:\d+, waiting for a debugger"])


def case_fault(grugsim, elf):
    gdb_case([grugsim, "elf", elf, "--gdb-wait"], elf, ["continue", "p/x $pc", "continue"], 3,
             [r"^Program received signal SIGSEGV, Segmentation fault\.$",
              r"^\$1 = 0x800[0-9a-f]{5}$",
              r"^Program terminated with signal SIGSEGV, Segmentation fault\.$"],
             [r"fault: host hart 0: load access fault at 0x800[0-9a-f]{5} \(main"])


def case_simt_threads(grugsim, scene, out_dir):
    """grugsim run stopped in the host program's simt_wait while the kernel runs: the SIMT warps
    are GDB threads, each with its registers, pc and backtrace; the frame then completes."""
    shutil.rmtree(out_dir, ignore_errors=True)
    frame_elf = FRAME_ELF(grugsim)
    gdb_case([grugsim, "run", "--scene", scene, "--width", "16", "--height", "16", "--grid", "128",
              "--out", out_dir, "--gdb-wait"], frame_elf,
             ["break simt_wait", "continue", "info threads", "thread 2", "p $pc", "p/x $sp",
              "bt 1", "thread 1", "delete", "continue"], 0,
             [r"^Thread 1 hit Breakpoint 1, simt_wait ",
              r"^\* 1 +Thread 1 \(host core\) +simt_wait ",
              r"^  2 +Thread (\d+) \(simt core \d+ warp \d+ lane \d+ \(lanes 0x[0-9a-f]+ next, "
              r"0xffff live\)\) +0x800[0-9a-f]{5} in \w+",
              r"^\[Switching to thread 2 \(Thread \d+\)\]$",
              r"^\$1 = \(void \(\*\)\(\)\) 0x800[0-9a-f]{5} <\w+(\+\d+)?>$",
              r"^\$2 = 0x8[0-9a-f]{7}$",  # a lane's stack
              r"^#0 +0x800[0-9a-f]{5} in \w+ \(",
              r"^\[Switching to thread 1 \(Thread 1\)\]$",
              r"^\[Inferior 1 \(Remote target\) exited normally\]$"],
             [r"agreement with Embree +100\.0000%", r"match with native reference +100\.0000%"])


def case_detach(grugsim, elf):
    gdb_case([grugsim, "elf", elf, "--gdb-wait", "--pass-exit-code"], elf,
             ["break accumulate", "continue", "p n", "detach"], 15,
             [r"^Breakpoint 1, accumulate \(n=5\)", r"^\$1 = 5$",
              r"^\[Inferior 1 \(Remote target\) detached\]$"],
             [r"^gdb_target: result 15$"])


def case_kill_run(grugsim, scene, out_dir):
    shutil.rmtree(out_dir, ignore_errors=True)
    gdb_case([grugsim, "run", "--scene", scene, "--width", "8", "--height", "8", "--grid", "128",
              "--out", out_dir, "--gdb-wait"], None, ["p/x $pc", "kill"], 3,
             [r"^\$1 = 0x80000000$", r"^\[Inferior 1 \(Remote target\) killed\]$"],
             [r"the frame did not complete: fault: host hart 0: killed at 0x80000000 .*the "
              r"debugger killed the run \(GDB kill\)"])
    for f in ("config.json", "image.png", "stats.json", "agreement.json", "reference.json"):
        if not os.path.getsize(os.path.join(out_dir, f)):
            fail(f"{f} not written after the kill")


class Rsp:
    """A minimal RSP client: ack mode, one packet at a time."""

    def __init__(self, port):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT)
        self.buf = b""

    def _byte(self):
        while not self.buf:
            data = self.s.recv(4096)
            if not data:
                raise EOFError("connection closed")
            self.buf += data
        c, self.buf = self.buf[:1], self.buf[1:]
        return c

    def send(self, payload):
        body = payload.encode("latin-1") if isinstance(payload, str) else payload
        self.s.sendall(b"$" + body + b"#%02x" % (sum(body) % 256))
        if self._byte() != b"+":
            raise RuntimeError(f"no ack for {payload!r}")

    def reply(self):
        while self._byte() != b"$":
            pass
        data = b""
        while (c := self._byte()) != b"#":
            data += c
        cs = self._byte() + self._byte()
        if int(cs, 16) != sum(data) % 256:
            raise RuntimeError(f"bad checksum on {data!r}")
        self.s.sendall(b"+")
        out, i = b"", 0
        while i < len(data):  # unescape
            if data[i:i + 1] == b"}":
                out += bytes([data[i + 1] ^ 0x20])
                i += 2
            else:
                out += data[i:i + 1]
                i += 1
        return out.decode("latin-1")

    def ask(self, payload):
        self.send(payload)
        return self.reply()


def case_rsp(grugsim, elf):
    p, port, err = start_grugsim([grugsim, "elf", elf, "--gdb-wait",
                                  "--max-instructions", "80000000"])
    log = []
    try:
        c = Rsp(port)

        def check(payload, pattern):
            r = c.ask(payload)
            log.append(f"{payload[:40]!r} -> {r[:120]!r}")
            if not re.fullmatch(pattern, r, re.S):
                raise RuntimeError(f"{payload!r} answered {r[:200]!r}, expected /{pattern}/")
            return r

        check("qSupported:multiprocess+;swbreak+;hwbreak+;xmlRegisters=riscv",
              r"PacketSize=[0-9a-f]+;qXfer:features:read\+.*")
        check("vMustReplyEmpty", "")
        check("?", r"T05thread:1;")
        check("qAttached", "1")
        check("qC", "QC1")
        check("Hg0", "OK")
        xml, off = "", 0
        while True:
            r = check(f"qXfer:features:read:target.xml:{off:x},200", r"[ml].*")
            xml += r[1:]
            off += len(r) - 1
            if r[0] == "l":
                break
        for want in ('<feature name="org.gnu.gdb.riscv.cpu">', 'name="pc" bitsize="32" regnum="32"',
                     '<feature name="org.gnu.gdb.riscv.fpu">', 'name="ft0" bitsize="32" regnum="33"',
                     'name="fcsr" bitsize="32" regnum="68"', '<feature name="org.gnu.gdb.riscv.csr">',
                     'name="mstatus" bitsize="32" regnum="833"'):
            if want not in xml:
                raise RuntimeError(f"target.xml lacks {want}: {xml}")
        g = check("g", r"[0-9a-f]+")
        if len(g) % 8 or len(g) // 8 < 69:
            raise RuntimeError(f"g gives {len(g) // 8} registers")
        check("p20", "00000080")  # pc = 0x80000000, little-endian
        check("P5=78563412", "OK")  # t0
        check("p5", "78563412")
        check("p341", r"[0-9a-f]{8}")  # mstatus (65 + 0x300 = 0x341)
        check("p1000", r"E\d\d")
        # Memory through the bus's debug path: global memory, then X with every escaped byte.
        check("M88000000,4:deadbeef", "OK")
        check("m88000000,4", "deadbeef")
        data = bytes(range(256))
        esc = b"".join(b"}" + bytes([b ^ 0x20]) if b in b"}#$*" else bytes([b]) for b in data)
        c.send(b"X88000100,100:" + esc)
        if (r := c.reply()) != "OK":
            raise RuntimeError(f"X answered {r!r}")
        check("m88000100,100", data.hex())
        check("m20000000,4", r"E\d\d")  # unmapped
        # A step, then a breakpoint at the next pc.
        check("vCont?", r"vCont;c;C;s;S")
        check("vCont;s:1", r"T05thread:1;")
        pc = int.from_bytes(bytes.fromhex(check("p20", r"[0-9a-f]{8}")), "little")
        check("Z0,%x,4" % (pc + 4), "OK")
        check("c", r"T05thread:1;")
        check("p20", (pc + 4).to_bytes(4, "little").hex())
        check("z0,%x,4" % (pc + 4), "OK")
        # Run, Ctrl-C: SIGINT.
        c.send("c")
        time.sleep(0.5)
        c.s.sendall(b"\x03")
        r = c.reply()
        log.append(f"Ctrl-C -> {r!r}")
        if r != "T02thread:1;":
            raise RuntimeError(f"Ctrl-C answered {r!r}")
        # Running again, the debugger vanishes without a detach.
        c.send("c")
        c.s.close()
    except (RuntimeError, EOFError, OSError) as e:
        p.kill()
        status, out, err = finish_grugsim(p, err)
        fail(str(e), ("protocol", "\n".join(log)), ("grugsim stdout", out), ("grugsim stderr", err))
    status, out, err = finish_grugsim(p, err)
    outputs = [("protocol", "\n".join(log)), ("grugsim stdout", out), ("grugsim stderr", err)]
    if status != 3:
        fail(f"grugsim exited {status}, expected 3 (the instruction limit)", *outputs)
    expect(err, [r"gdb: the debugger disconnected unexpectedly; the run continues as if detached",
                 r"runaway: 80000000 instructions executed"], "grugsim's stderr", outputs)
    print("\n".join(log))
    print(err)


def model_stats(out_dir):
    """A run's statistics without the host-time ones (which no two runs share)."""
    import json
    with open(os.path.join(out_dir, "stats.json"), encoding="utf-8") as f:
        stats = json.load(f)
    return {k: v.get("value") for k, v in stats.items()
            if not re.search(r"seconds|per_second|mips|provenance", k)}


def case_run_interrupt(grugsim, scene, out_dir):
    """Ctrl-C while the frame's host program sleeps in wfi (the SIMT cluster runs the kernel):
    the core stops in the driver's wait, and continued, the frame completes with every model
    statistic equal to a run without a debugger (no simulated time passed while stopped)."""
    plain = out_dir + "_plain"
    shutil.rmtree(out_dir, ignore_errors=True)
    shutil.rmtree(plain, ignore_errors=True)
    frame = [grugsim, "run", "--scene", scene, "--width", "128", "--height", "128", "--kernel",
             "kdtree", "--mode", "timed"]
    subprocess.run(frame + ["--out", plain], capture_output=True, check=True, timeout=TIMEOUT)
    p, port, err = start_grugsim(frame + ["--out", out_dir, "--gdb-wait"])
    log = []
    try:
        c = Rsp(port)
        c.ask("qSupported")
        c.send("c")
        time.sleep(0.6)  # the simulation takes about 2 s
        c.s.sendall(b"\x03")
        r = c.reply()
        log.append(f"Ctrl-C -> {r!r}")
        if r != "T02thread:1;":
            raise RuntimeError(f"Ctrl-C answered {r!r}")
        pc = int.from_bytes(bytes.fromhex(c.ask("p20")), "little")
        log.append(f"pc {pc:#x}")
        # The SIMT warps as threads, read only.
        ids = c.ask("qfThreadInfo")
        while (more := c.ask("qsThreadInfo")) != "l":
            ids += "," + more[1:]
        log.append(f"threads {ids[:60]}...")
        threads = [int(t, 16) for t in ids[1:].split(",")]
        if threads[0] != 1 or len(threads) < 2:
            raise RuntimeError(f"qfThreadInfo gave {ids!r}")
        warp = threads[1]
        name = bytes.fromhex(c.ask(f"qThreadExtraInfo,{warp:x}")).decode()
        log.append(f"thread {warp}: {name}")
        if not re.fullmatch(r"simt core \d+ warp \d+ lane \d+ \(lanes 0x[0-9a-f]+ next, "
                            r"0x[0-9a-f]+ live\)", name):
            raise RuntimeError(f"thread {warp} is {name!r}")
        for packet, want in ((f"T{warp:x}", "OK"), (f"Hg{warp:x}", "OK"), ("P5=00000000", "E01"),
                             ("G" + "00" * 4, "E01"), ("Hg1", "OK"), ("Hgfffff", "E01")):
            if (r := c.ask(packet)) != want:
                raise RuntimeError(f"{packet} answered {r!r}, expected {want!r}")
        c.ask(f"Hg{warp:x}")
        wpc = int.from_bytes(bytes.fromhex(c.ask("p20")), "little")
        g = c.ask("g")
        c.ask("Hg1")
        log.append(f"thread {warp} pc {wpc:#x}, g {len(g) // 8} registers")
        if not 0x80000000 <= wpc < 0x80100000 or wpc == pc or len(g) // 8 < 69:
            raise RuntimeError(f"thread {warp}: pc {wpc:#x}, {len(g) // 8} registers")
        # Stopped: the simulation does not advance (the frame's progress stays put).
        time.sleep(0.5)
        r = c.ask("c")
        log.append(f"continue -> {r!r}")
        if r != "W00":
            raise RuntimeError(f"the frame ended with {r!r}, expected W00")
    except (RuntimeError, EOFError, OSError) as e:
        p.kill()
        status, out, err = finish_grugsim(p, err)
        fail(str(e), ("protocol", "\n".join(log)), ("grugsim stdout", out), ("grugsim stderr", err))
    status, out, err = finish_grugsim(p, err)
    outputs = [("protocol", "\n".join(log)), ("grugsim stdout", out), ("grugsim stderr", err)]
    if status != 0:
        fail(f"grugsim exited {status}, expected 0", *outputs)
    expect(out, [r"agreement with Embree +100\.0000%", r"match with native reference +100\.0000%"],
           "grugsim's output", outputs)
    sym = subprocess.run(["riscv64-unknown-elf-addr2line", "-f", "-e", FRAME_ELF(grugsim),
                          f"{pc:x}"], capture_output=True, text=True).stdout.split("\n")[0]
    log.append(f"stopped in {sym}")
    if not sym.startswith(("simt_wait", "irq_wait_for_interrupt", "simt_poll", "simt_busy")):
        fail(f"Ctrl-C stopped the host in {sym}, not in the SIMT driver's wait", *outputs)
    a, b = model_stats(plain), model_stats(out_dir)
    differ = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
    if differ:
        fail(f"{len(differ)} statistics differ from the run without a debugger: {differ[:10]}",
             *outputs)
    log.append(f"{len(a)} model statistics equal to the run without a debugger "
               f"(sim.cycles {b['sim.cycles']})")
    print("\n".join(log))
    print(out)


def FRAME_ELF(grugsim):
    return os.path.join(os.path.dirname(grugsim), "firmware", "frame", "frame.elf")


def case_port_in_use(grugsim, elf):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        p = subprocess.run([grugsim, "elf", elf, "--gdb", str(port)], capture_output=True,
                           text=True, timeout=TIMEOUT)
    outputs = [("grugsim stdout", p.stdout), ("grugsim stderr", p.stderr)]
    if p.returncode != 2:
        fail(f"grugsim exited {p.returncode}, expected 2", *outputs)
    expect(p.stderr, [rf"^grugsim: error: GDB stub \(gdb\.address, gdb\.port\): cannot listen on "
                      rf"127\.0\.0\.1 port {port}: Address already in use$"],
           "grugsim's stderr", outputs)
    if "gdb_target: result" in p.stdout:
        fail("the program ran", *outputs)
    print(p.stderr)


def main():
    if GDB is None:
        sys.exit("gdb_test: gdb-multiarch is not installed (tools/setup.sh installs it)")
    case, grugsim = sys.argv[1], sys.argv[2]
    {"session": case_session, "fault": case_fault, "detach": case_detach, "kill_run": case_kill_run, "rsp": case_rsp,
     "port_in_use": case_port_in_use, "run_interrupt": case_run_interrupt,
     "simt_threads": case_simt_threads}[case](grugsim, *sys.argv[3:])
    print("gdb_test: passed")


if __name__ == "__main__":
    main()
