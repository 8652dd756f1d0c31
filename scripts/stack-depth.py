#!/usr/bin/env python3
"""The deepest call chain of an ARM (Thumb-2) ELF by its frames, from the disassembly.

    python3 scripts/stack-depth.py ELF [ROOT]

Each function's frame is what its prologue reserves (push / stmdb, vpush, sub sp); the
depth of a function is its frame plus the deepest of its callees (bl, and b to another
function: a tail call). ROOT defaults to the firmware's scenario loop. A cross-check of the
painted high-water mark that scripts/firmware-qemu.sh measures, not a replacement: calls
through pointers are not seen, and a function's frame is counted whole wherever it calls.
"""
import re
import subprocess
import sys


def regs(spec):
    n = 0
    for r in spec.split(","):
        r = r.strip()
        if "-" in r:
            a, b = r.split("-")
            n += int(b[1:]) - int(a[1:]) + 1
        elif r:
            n += 1
    return n


def main():
    elf = sys.argv[1]
    root = sys.argv[2] if len(sys.argv) > 2 else "quadland_firmware::scenario::run"
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", elf],
                         capture_output=True, text=True, check=True).stdout
    funcs, cur = {}, None
    for line in dis.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if m:
            cur = m.group(1)
            funcs[cur] = {"frame": 0, "calls": set()}
            continue
        if cur is None:
            continue
        f = funcs[cur]
        if m := re.search(r"\t(push|stmdb)\s+(sp!, )?\{([^}]*)\}", line):
            f["frame"] += 4 * regs(m.group(3))
        elif m := re.search(r"\tvpush\s+\{([^}]*)\}", line):
            f["frame"] += 8 * regs(m.group(1))
        elif m := re.search(r"\tsub(\.w|w)?\s+sp, (sp, )?#(\d+)", line):
            f["frame"] += int(m.group(3))
        elif m := re.search(r"\t(bl|b|b\.w)\s+[0-9a-f]+ <(.*)>$", line):
            target = re.sub(r"\+0x[0-9a-f]+$", "", m.group(2))
            if target != cur:
                f["calls"].add(target)
    memo = {}

    def depth(fn, seen):
        if fn in memo:
            return memo[fn]
        f = funcs.get(fn)
        if not f:
            return 0, []
        best = (0, [])
        for c in f["calls"]:
            if c not in seen:
                d = depth(c, seen | {fn})
                if d[0] > best[0]:
                    best = d
        memo[fn] = (f["frame"] + best[0], [f"{f['frame']:6d}  {fn}"] + best[1])
        return memo[fn]

    total, chain = depth(root, frozenset())
    print(f"{total} B deepest from {root}:")
    print("\n".join(chain))


if __name__ == "__main__":
    main()
