#!/usr/bin/env python3
"""Footprint of a linked firmware image by origin, from its GNU ld map file.

usage: tools/footprint.py FIRMWARE.map

Prints .text+.rodata, .data and .bss per origin (the fmcwtrack core, the firmware itself,
newlib, libgcc, libstdc++, ...) for the input sections the linker kept after --gc-sections.
tools/cross runs it after arm-none-eabi-size.
"""

import collections
import re
import sys

SECTION = re.compile(
    r"^ (\.(?:text|rodata|data|bss|ARM\.exidx|ARM\.extab)\S*)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)",
    re.M,
)
ORIGINS = [
    ("libfmcwtrack_core", "fmcwtrack core"),
    ("firmware.dir", "firmware example"),
    ("libc_nano", "newlib-nano libc"),
    ("libc.a", "newlib libc"),
    ("libm", "libm"),
    ("libgcc", "libgcc"),
    ("libstdc++", "libstdc++"),
    ("libsupc++", "libstdc++"),
    ("libnosys", "libnosys"),
]


def origin(path: str) -> str:
    for key, name in ORIGINS:
        if key in path:
            return name
    return "startup (" + path.rsplit("/", 1)[-1] + ")"


def main() -> int:
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) == 2 else 2
    try:
        text = open(sys.argv[1], encoding="utf-8", errors="replace").read()
    except OSError as e:
        print(f"footprint.py: error: {e}", file=sys.stderr)
        return 2
    text = text.split("Linker script and memory map", 1)[-1]
    sizes: collections.Counter = collections.Counter()
    for sec, _addr, size, path in SECTION.findall(text):
        n = int(size, 16)
        if n == 0:
            continue
        kind = "data" if sec.startswith(".data") else "bss" if sec.startswith(".bss") else "text"
        sizes[(origin(path), kind)] += n
    names = sorted(
        {o for o, _ in sizes}, key=lambda o: -sum(sizes[(o, k)] for k in ("text", "data", "bss"))
    )
    print(f"{'origin':24s} {'text+rodata':>11s} {'data':>7s} {'bss':>8s}")
    for o in names:
        print(f"{o:24s} {sizes[(o, 'text')]:11d} {sizes[(o, 'data')]:7d} {sizes[(o, 'bss')]:8d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
