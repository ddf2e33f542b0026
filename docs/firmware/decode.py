"""Decode the firmware's semihosting output: ``= <what> <index> <count>`` then ``count`` hex IEEE-754 bit patterns.

    qemu-system-arm ... -kernel prog.elf 2>&1 | python3 decode.py

prints each block in decimal. ``parse(text)`` returns ``{(what, index): [float, ...]}`` (8 hex digits are a
float, 16 a double); lines outside blocks are ignored, a malformed or short block is an error.
"""

from __future__ import annotations

import struct
import sys


def value(word: str) -> float:
    fmt = {8: ">f", 16: ">d"}.get(len(word))
    if fmt is None:
        raise ValueError(f"not an IEEE-754 bit pattern: {word!r}")
    return struct.unpack(fmt, bytes.fromhex(word))[0]


def parse(text: str) -> dict[tuple[str, int], list[float]]:
    blocks: dict[tuple[str, int], list[float]] = {}
    lines = iter(text.splitlines())
    for line in lines:
        if not line.startswith("= "):
            continue
        what, index, count = line[2:].split()
        key = (what, int(index))
        if key in blocks:
            raise ValueError(f"block {key} printed twice")
        try:
            blocks[key] = [value(next(lines).strip()) for _ in range(int(count))]
        except StopIteration:
            raise ValueError(f"block {key}: output ended before its {count} values") from None
    return blocks


if __name__ == "__main__":
    for (what, index), values in parse(sys.stdin.read()).items():
        print(f"{what}[{index}] = [{', '.join(f'{v:.9g}' for v in values)}]")
