#!/usr/bin/env python3
"""Compares two conformance case files (conformance/case_file.h) for recorded_cases_test.sh.

The same kernel, seed, parameters (to 1e-9 relative) and arrays of the same sizes; the arrays
agree byte for byte, or, where the simulator's floating point may differ on another CPU (Embree
picks its code path at run time), within a stated tolerance: images (u8) differ by at most 2 on
at most 0.1 % of bytes, float arrays by at most 1e-4 relative (NaN where the other has NaN)
on at most 0.1 % of values. Exit 0 when they agree, 1 with the reason otherwise.
"""
import math
import struct
import sys


def read(path):
    data = open(path, "rb").read()
    end = data.index(b"\ndata\n") + len(b"\ndata\n")
    header = data[:end].decode().split("\n")
    numbers, blobs, order, meta = {}, {}, [], {}
    for line in header[1:]:
        w = line.split()
        if not w or w[0] == "data":
            continue
        if w[0] in ("kernel", "seed"):
            meta[w[0]] = w[1]
        elif w[0] == "number":
            numbers[w[1]] = [float(v) for v in w[3:]]
        elif w[0] == "blob":
            order.append((w[1], int(w[2])))
    pos = end
    for name, size in order:
        blobs[name] = data[pos:pos + size]
        pos += size
    return meta, numbers, blobs


def close(a, b, rel):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-30)


def main(a_path, b_path):
    ma, na, ba = read(a_path)
    mb, nb, bb = read(b_path)
    if ma != mb or set(na) != set(nb) or set(ba) != set(bb):
        return "kernel, seed or the set of parameters and arrays differ"
    for k in na:
        if len(na[k]) != len(nb[k]) or not all(close(x, y, 1e-9) for x, y in zip(na[k], nb[k])):
            return f"parameter {k} differs"
    for k in ba:
        x, y = ba[k], bb[k]
        if len(x) != len(y):
            return f"array {k}: {len(x)} against {len(y)} bytes"
        if x == y:
            continue
        if k == "input.image":
            off = [abs(p - q) for p, q in zip(x, y) if p != q]
            if max(off) > 2 or len(off) > len(x) // 1000:
                return f"array {k}: {len(off)} bytes differ, by up to {max(off)}"
            continue
        fx = struct.unpack(f"<{len(x) // 4}f", x)
        fy = struct.unpack(f"<{len(y) // 4}f", y)
        off = sum(1 for p, q in zip(fx, fy) if not close(p, q, 1e-4))
        if off > len(fx) // 1000:
            return f"array {k}: {off} of {len(fx)} values differ beyond 1e-4"
    return None


if __name__ == "__main__":
    why = main(sys.argv[1], sys.argv[2])
    if why:
        print(f"{sys.argv[1]}: {why}", file=sys.stderr)
        sys.exit(1)
