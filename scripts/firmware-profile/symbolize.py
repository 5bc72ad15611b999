#!/usr/bin/env python3
"""Per-function instruction counts of one agent's ticks from pcprof's per-PC counts.

usage: symbolize.py ELF PROF BANK

Prints, per tick (the counts divided by the ticks of that bank): the mean and max of the
instructions per tick; the out-of-line functions (the ELF's symbol table: inlined code counts
to the function it was inlined into); the innermost source function of each instruction after
inlining and the functions on its inline stack (llvm-addr2line -i); and the source lines."""
import bisect
import collections
import subprocess
import sys

elf, prof, bank = sys.argv[1], sys.argv[2], sys.argv[3]
counts = {}
for line in open(prof):
    if line.startswith("calls"):
        ticks = int(line.split()[1 + int(bank)])
        continue
    b, pc, n = line.split()
    if b == bank:
        counts[int(pc, 16)] = int(n)
per_tick = [int(l.split()[2]) for l in open(prof + ".ticks") if l.split()[0] == bank]

syms = []
nm = subprocess.run(["llvm-nm", "-C", "--defined-only", "-S", "-n", elf],
                    capture_output=True, text=True, check=True).stdout
for line in nm.splitlines():
    parts = line.split(None, 3)
    if len(parts) == 4 and parts[2] in "tTwW":
        syms.append((int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]))
syms.sort()
starts = [s[0] for s in syms]


def symbol(pc):
    i = bisect.bisect_right(starts, pc) - 1
    if i >= 0 and pc < syms[i][0] + max(syms[i][1], 2):
        return syms[i][2]
    return "??"


own = collections.Counter()
for pc, n in counts.items():
    own[symbol(pc)] += n

# One marker address after each PC ends its frame list (0x0 is the vector table).
pcs = sorted(counts)
a2l = subprocess.run(["llvm-addr2line", "-f", "-i", "-C", "-e", elf],
                     input="".join(f"{pc:#x}\n0x0\n" for pc in pcs),
                     capture_output=True, text=True, check=True).stdout.splitlines()
inner, stack, lines = collections.Counter(), collections.Counter(), collections.Counter()
i = 0
for pc in pcs:
    frames = []
    while i + 1 < len(a2l):
        name, loc = a2l[i], a2l[i + 1]
        i += 2
        if name == "__vector_table":
            break
        frames.append((name, loc))
    frames = frames or [("??", "??")]
    n = counts[pc]
    inner[frames[0][0]] += n
    lines[frames[0][1].split(" ")[0]] += n
    for name in {f for f, _ in frames}:
        stack[name] += n

agent = "3-CPU" if any("firmware_cpu" in s for s in own) else "3-RCC"
print(f"{agent}: {ticks} ticks, instructions per tick mean {sum(per_tick) / max(len(per_tick), 1):.0f}, "
      f"max {max(per_tick, default=0)} (tick {per_tick.index(max(per_tick)) if per_tick else '-'})")


def show(title, c, k):
    print(f"== {title}")
    for name, n in c.most_common(k):
        print(f"{n / max(ticks, 1):9.1f}  {name[:200]}")


show("out-of-line functions (inlined code counted to its caller)", own, 45)
show("innermost function after inlining", inner, 45)
show("every function on the inline stack", stack, 70)
show("source lines", lines, 40)
