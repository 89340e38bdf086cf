"""bad_scene_test.py CASE GRUGSIM WORKDIR: `grugsim scene` on a scene file that this script
writes into WORKDIR and that no loader may accept (issue 19: no wrong answer, no crash, no
silent loss). Each case checks that grugsim exits with status 2, that its output has the one
message naming the file and what is wrong with it, and that nothing past the file was read.

Cases:
  deep_json_gltf    a .gltf whose "extras" nest arrays 30,000 deep (60 KB): the parser's stack
                    overflowed (SIGSEGV); now refused first, naming the depth and the limit 128
  deep_json_glb     the same JSON as the one chunk of a .glb container
  empty_file        an empty .glb: "the file is empty"
  random_bytes_glb  random bytes (an ELF magic, an ANSI escape, NUL, 0xff) named .glb: what the
                    file is not, its first bytes quoted as escapes, no raw byte in the output
Prints "bad_scene_test: passed" and exits 0, else names the failed check and exits 1."""
import os
import re
import struct
import subprocess
import sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from cli_check import fail, expect  # noqa: E402

DEPTH = 30000
JUNK = b"\x7fELF\x01\x9b\x1b[2J\x00\xff"


def deep_gltf(path, depth):
    """A glTF whose "extras" nest arrays `depth` deep; a .glb container (one JSON chunk, padded
    with spaces to 4 bytes) when `path` ends in .glb, else .gltf text."""
    text = '{"asset":{"version":"2.0"},"extras":' + "[" * depth + "]" * depth + "}"
    data = text.encode("ascii")
    if path.endswith(".glb"):
        data += b" " * (-len(data) % 4)
        data = (b"glTF" + struct.pack("<II", 2, 12 + 8 + len(data))
                + struct.pack("<I", len(data)) + b"JSON" + data)
    with open(path, "wb") as f:
        f.write(data)


def scene(grugsim, path):
    """`grugsim scene PATH --grid 128`, its exit status 2 checked. Returns its output (stdout
    and stderr as one stream) as bytes, to look for raw bytes of the file, and as text."""
    p = subprocess.run([grugsim, "scene", path, "--grid", "128"], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    text = p.stdout.decode("utf-8", errors="backslashreplace")
    print(text)
    if p.returncode != 2:
        fail(f"grugsim scene {os.path.basename(path)} exited {p.returncode}, expected 2")
    if re.search(r"^ +triangles ", text, re.M):
        fail("grugsim scene went on past the file: it reported the scene's triangles")
    return p.stdout, text


def case_deep_json(grugsim, work, ext):
    path = os.path.join(work, f"deep.{ext}")
    deep_gltf(path, DEPTH)
    _, text = scene(grugsim, path)
    where = "the JSON" if ext == "gltf" else r"glb chunk 0 \(JSON\)"
    expect(text, rf"deep\.{ext}: {where} nests arrays and objects {DEPTH + 1} levels deep "
           r"\(at byte [0-9]+\); the limit is 128$", "message naming the depth and the limit")


def case_empty_file(grugsim, work):
    path = os.path.join(work, "empty.glb")
    open(path, "wb").close()
    _, text = scene(grugsim, path)
    expect(text, r"empty\.glb: the file is empty$", "message that the file is empty")


def case_random_bytes(grugsim, work):
    path = os.path.join(work, "junk.glb")
    with open(path, "wb") as f:
        f.write(JUNK)
    raw, text = scene(grugsim, path)
    quoted = "".join(chr(b) if 0x20 <= b < 0x7f else f"\\x{b:02x}" for b in JUNK)
    want = ("junk.glb: neither a glb (it does not start with the magic 'glTF') nor glTF JSON "
            f"(it does not start with '{{'); first bytes: {quoted}")
    if want not in text:
        fail(f"no message naming what the file is not, with its first bytes quoted: {want!r}")
    unprintable = [b for b in JUNK if b < 0x20 or b >= 0x7f]
    leaked = [f"0x{b:02x}" for b in unprintable if bytes([b]) in raw]
    if leaked:
        fail(f"raw bytes of the file in the output: {', '.join(leaked)}")


def main():
    case, grugsim, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    {"deep_json_gltf": lambda: case_deep_json(grugsim, work, "gltf"),
     "deep_json_glb": lambda: case_deep_json(grugsim, work, "glb"),
     "empty_file": lambda: case_empty_file(grugsim, work),
     "random_bytes_glb": lambda: case_random_bytes(grugsim, work)}[case]()
    print("bad_scene_test: passed")


if __name__ == "__main__":
    main()
