#!/usr/bin/env python3
"""Writes the scenario a checkpoint was written for, byte for byte as stored, so that
`icedrill simulate -s OUT --restart CHECKPOINT` finds the same scenario (docs/run-file.md:
the checkpoint starts with its magic line, then the scenario as a u64-length-prefixed string).

Usage: scripts/checkpoint-scenario.py CHECKPOINT OUT.json
"""
import struct
import sys


def main(ckpt, out):
    with open(ckpt, "rb") as f:
        if f.readline() != b"icedrill-checkpoint 1\n":
            sys.exit(f"checkpoint-scenario.py: {ckpt} is not an icedrill checkpoint")
        n = struct.unpack("<Q", f.read(8))[0]
        text = f.read(n)
    if len(text) != n:
        sys.exit(f"checkpoint-scenario.py: {ckpt} is truncated")
    with open(out, "wb") as f:
        f.write(text)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
