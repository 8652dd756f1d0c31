#!/usr/bin/env python3
"""What an ELF's instructions are, by source file of this repository.

    python3 scripts/text-by-file.py ELF

Every instruction address goes through `arm-none-eabi-addr2line -i` (its inlining chain,
innermost first) and counts in the innermost file of this repository on that chain: code of
nalgebra or `core` inlined into a repository function counts there. Instructions with no
repository file on their chain count under their library. Sizes are the distance to the
next instruction (at most 4 B; padding and literal pools are left out).
"""
import collections
import os
import re
import subprocess
import sys


def main():
    elf = sys.argv[1]
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + "/"
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
                         capture_output=True, text=True, check=True).stdout
    addrs = sorted({int(m.group(1), 16) for m in re.finditer(r"^\s+([0-9a-f]+):\t", dis, re.M)})
    sizes = [min((addrs[i + 1] if i + 1 < len(addrs) else a + 2) - a, 4) for i, a in enumerate(addrs)]
    out = subprocess.run(["arm-none-eabi-addr2line", "-i", "-a", "-e", elf],
                         input="\n".join(hex(a) for a in addrs), capture_output=True, text=True,
                         check=True).stdout.splitlines()
    chains, cur = {}, None
    for line in out:
        if line.startswith("0x"):
            cur = int(line, 16)
            chains[cur] = []
        else:
            chains[cur].append(line.rsplit(":", 1)[0])
    total = collections.Counter()
    for a, size in zip(addrs, sizes):
        files = chains.get(a, [])
        mine = [f for f in files if f.startswith(repo)]
        if mine:
            key = mine[0][len(repo):]
        elif files and files[0] != "??":
            f = files[-1]
            key = next((f"({lib})" for lib in ("nalgebra", "libm", "compiler_builtins", "cortex-m")
                        if lib in f), "(core)" if "/rustc/" in f else f)
        else:
            key = "(unknown)"
        total[key] += size
    for key, n in total.most_common():
        print(f"{n:7d}  {key}")
    print(f"{sum(total.values()):7d}  instruction bytes in all")


if __name__ == "__main__":
    main()
