#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpus, tests/fuzz/corpus/<target>/ (docs/RELIABILITY.md).

    tests/fuzz/make_corpus.py [--data DIR]

Two kinds of seed:
* hand-made: small valid files of each format and variant the readers take (every C3D processor
  and data kind, TRC with and without gaps, PNG/PGM/TIFF/JPEG of each depth the readers meet, ...),
  plus a few that sit just past a reader's checks. Written by the code below, in pure Python (the
  standard library only), the same bytes on every run.
* real: cut from the real files of tests/data (its README.md says where they come from), as small
  as they can be while still real: the first frames of the four mocap files (the C3D header's last
  frame moved to match, so the file is consistent), a 64x64 crop of the Willow Garage map, OpenCV's
  published calibration file. Their names start with `real_`; corpus/PROVENANCE.md names their
  sources and licences (all redistributable). Without that folder those files are left as they
  are, and the rest is written anew.

The corpus is checked in; run this after changing a format, and commit what it writes. Each
target's folder is emptied first (of its hand-made files; of all files when tests/data is
there), so a seed dropped here disappears there too. Inputs that once made a target fail go to
tests/fuzz/regressions/<target>/ instead, by hand: this script never touches that folder.

Files of several parts (a map's YAML and image, a recording folder) are one input whose sections
start with a line `@@ NAME` (tests/fuzz/fuzz_support.h, split_input).
"""
import argparse
import math
import pathlib
import struct
import sys
import zlib

HERE = pathlib.Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
REPO = HERE.parent.parent

seeds = {}  # target -> {name: bytes}


def seed(target, name, data):
    if isinstance(data, str):
        data = data.encode()
    seeds.setdefault(target, {})[name] = bytes(data)


def container(first, *files):
    """One input holding several files: `first`, then each (name, bytes) after an `@@ name` line."""
    out = first.encode() if isinstance(first, str) else bytes(first)
    for name, data in files:
        data = data.encode() if isinstance(data, str) else bytes(data)
        out += b"\n@@ " + name.encode() + b"\n" + data
    return out


# --- PNG ----------------------------------------------------------------------------------------

def png_chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def png_filter_rows(rows, bpp):
    """Rows of bytes, each filtered with filter type (row index mod 5): every unfilter path."""
    out = bytearray()
    prev = bytes(len(rows[0])) if rows else b""
    for y, row in enumerate(rows):
        kind = y % 5
        out.append(kind)
        for x, v in enumerate(row):
            a = row[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            predictor = [0, a, b, (a + b) // 2, paeth(a, b, c)][kind]
            out.append((v - predictor) & 0xFF)
        prev = row
    return bytes(out)


def png(width, height, colour_type, bit_depth, pixel, palette=None, interlace=False):
    """pixel(x, y) -> tuple of samples. Bit depths 8 and 16, and 1 for grey (not interlaced)."""
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour_type]

    def row_bytes(xs, y):
        if bit_depth == 1:
            bits = [pixel(x, y)[0] & 1 for x in xs]
            bits += [0] * (-len(bits) % 8)
            return bytes(int("".join(map(str, bits[i:i + 8])), 2) for i in range(0, len(bits), 8))
        out = bytearray()
        for x in xs:
            for s in pixel(x, y):
                out += struct.pack(">H", s) if bit_depth == 16 else bytes([s])
        return bytes(out)

    bpp = max(1, channels * bit_depth // 8)
    if not interlace:
        raw = png_filter_rows([row_bytes(range(width), y) for y in range(height)], bpp)
    else:
        raw = b""
        for x0, y0, dx, dy in [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4),
                               (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]:
            xs = list(range(x0, width, dx))
            ys = list(range(y0, height, dy))
            if xs and ys:
                raw += png_filter_rows([row_bytes(xs, y) for y in ys], bpp)
    out = b"\x89PNG\r\n\x1a\n"
    out += png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0,
                                          1 if interlace else 0))
    if palette:
        out += png_chunk(b"PLTE", b"".join(bytes(c) for c in palette))
    out += png_chunk(b"IDAT", zlib.compress(raw, 9))
    out += png_chunk(b"IEND", b"")
    return out


# --- PNM ----------------------------------------------------------------------------------------

def pnm(kind, width, height, maxval, samples, comment=None):
    """samples: a flat list (row-major; per pixel 1 or 3 values; bits for P1/P4)."""
    head = f"P{kind}\n" + (f"# {comment}\n" if comment else "") + f"{width} {height}\n"
    if kind in (1, 4):
        if kind == 1:
            return (head + "\n".join(" ".join(str(samples[y * width + x]) for x in range(width))
                                     for y in range(height)) + "\n").encode()
        out = bytearray(head.encode())
        for y in range(height):
            bits = samples[y * width:(y + 1) * width] + [0] * (-width % 8)
            out += bytes(int("".join(map(str, bits[i:i + 8])), 2) for i in range(0, len(bits), 8))
        return bytes(out)
    head += f"{maxval}\n"
    if kind in (2, 3):
        per_row = width * (3 if kind == 3 else 1)
        return (head + "\n".join(" ".join(map(str, samples[r * per_row:(r + 1) * per_row]))
                                 for r in range(height)) + "\n").encode()
    fmt = ">H" if maxval > 255 else ">B"
    return head.encode() + b"".join(struct.pack(fmt, s) for s in samples)


# --- TIFF ---------------------------------------------------------------------------------------

def packbits(data):
    out = bytearray()
    for i in range(0, len(data), 128):
        chunk = data[i:i + 128]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def tiff(width, height, samples_per_pixel, bits, sample_format, data, big_endian=False,
         rows_per_strip=None, compression=1):
    """data: the pixel bytes, row-major, in the file's byte order."""
    e = ">" if big_endian else "<"
    rows_per_strip = rows_per_strip or height
    row_size = width * samples_per_pixel * bits // 8
    strips = []
    for y in range(0, height, rows_per_strip):
        strip = data[y * row_size:min(height, y + rows_per_strip) * row_size]
        strips.append(packbits(strip) if compression == 32773 else strip)
    image_at = 8
    offsets, at = [], image_at
    for s in strips:
        offsets.append(at)
        at += len(s)
    at += at % 2
    ifd_at = at
    entries = [
        (256, 4, [width]), (257, 4, [height]), (258, 3, [bits] * samples_per_pixel),
        (259, 3, [compression]), (262, 3, [2 if samples_per_pixel >= 3 else 1]),
        (273, 4, offsets), (277, 3, [samples_per_pixel]), (278, 4, [rows_per_strip]),
        (279, 4, [len(s) for s in strips]), (284, 3, [1]),
        (339, 3, [sample_format] * samples_per_pixel),
    ]
    extra_at = ifd_at + 2 + 12 * len(entries) + 4
    ifd, extra = bytearray(struct.pack(e + "H", len(entries))), bytearray()
    for tag, kind, values in entries:
        fmt = e + ("H" if kind == 3 else "I") * len(values)
        packed = struct.pack(fmt, *values)
        if len(packed) <= 4:
            field = packed + bytes(4 - len(packed))
        else:
            field = struct.pack(e + "I", extra_at + len(extra))
            extra += packed
        ifd += struct.pack(e + "HHI", tag, kind, len(values)) + field
    ifd += struct.pack(e + "I", 0)
    head = (b"MM\x00*" if big_endian else b"II*\x00") + struct.pack(e + "I", ifd_at)
    body = b"".join(strips)
    return head + body + bytes(ifd_at - 8 - len(body)) + bytes(ifd) + bytes(extra)


def floats(values, big_endian=False):
    return struct.pack((">" if big_endian else "<") + "f" * len(values), *values)


# --- JPEG (baseline, Huffman tables of fixed code lengths) --------------------------------------

ZIGZAG = sorted(((x, y) for x in range(8) for y in range(8)),
                key=lambda p: (p[0] + p[1], p[1] if (p[0] + p[1]) % 2 else p[0]))


class BitWriter:
    def __init__(self):
        self.out, self.acc, self.n = bytearray(), 0, 0

    def put(self, value, length):
        for i in range(length - 1, -1, -1):
            self.acc = (self.acc << 1) | ((value >> i) & 1)
            self.n += 1
            if self.n == 8:
                self.out.append(self.acc)
                if self.acc == 0xFF:
                    self.out.append(0)  # byte stuffing
                self.acc, self.n = 0, 0

    def flush(self):
        while self.n:
            self.put(1, 1)
        return bytes(self.out)


def huffman_table(symbols, length):
    """Every symbol gets a code of `length` bits, in order: a valid canonical table."""
    counts = [0] * 16
    counts[length - 1] = len(symbols)
    codes = {s: (i, length) for i, s in enumerate(symbols)}
    return bytes(counts) + bytes(symbols), codes


DC_SYMBOLS = list(range(12))
AC_SYMBOLS = [0x00, 0xF0] + [(run << 4) | size for run in range(16) for size in range(1, 11)]
DC_TABLE, DC_CODES = huffman_table(DC_SYMBOLS, 4)
AC_TABLE, AC_CODES = huffman_table(AC_SYMBOLS, 8)
QUANT = [2] * 64


def jpeg_category(v):
    return 0 if v == 0 else abs(v).bit_length()


def jpeg_value_bits(v):
    return v if v >= 0 else v + (1 << jpeg_category(v)) - 1


def fdct(block):
    out = [[0.0] * 8 for _ in range(8)]
    for v in range(8):
        for u in range(8):
            s = 0.0
            for y in range(8):
                for x in range(8):
                    s += block[y][x] * math.cos((2 * x + 1) * u * math.pi / 16) * \
                        math.cos((2 * y + 1) * v * math.pi / 16)
            cu = 1 / math.sqrt(2) if u == 0 else 1
            cv = 1 / math.sqrt(2) if v == 0 else 1
            out[v][u] = 0.25 * cu * cv * s
    return out


def encode_block(bits, block, predictor):
    coefficients = fdct([[p - 128 for p in row] for row in block])
    q = [int(round(coefficients[y][x] / QUANT[i])) for i, (x, y) in enumerate(ZIGZAG)]
    diff = q[0] - predictor
    code, length = DC_CODES[jpeg_category(diff)]
    bits.put(code, length)
    bits.put(jpeg_value_bits(diff), jpeg_category(diff))
    run = 0
    for v in q[1:]:
        if v == 0:
            run += 1
            continue
        while run > 15:
            bits.put(*AC_CODES[0xF0])
            run -= 16
        size = jpeg_category(v)
        bits.put(*AC_CODES[(run << 4) | size])
        bits.put(jpeg_value_bits(v), size)
        run = 0
    if run:
        bits.put(*AC_CODES[0x00])
    return q[0]


def segment(marker, payload):
    return bytes([0xFF, marker]) + struct.pack(">H", len(payload) + 2) + payload


def jpeg(width, height, pixel, colour=False, luma_sampling=(1, 1)):
    """pixel(x, y) -> (r, g, b); grey when not colour. Sizes need not be multiples of 8."""
    def sample(component, x, y):
        x, y = min(x, width - 1), min(y, height - 1)
        r, g, b = pixel(x, y)
        if not colour or component == 0:
            return 0.299 * r + 0.587 * g + 0.114 * b
        if component == 1:
            return -0.168736 * r - 0.331264 * g + 0.5 * b + 128
        return 0.5 * r - 0.418688 * g - 0.081312 * b + 128

    components = 3 if colour else 1
    h, v = luma_sampling if colour else (1, 1)
    mcu_w, mcu_h = 8 * h, 8 * v
    out = b"\xFF\xD8"
    out += segment(0xE0, b"JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00")
    out += segment(0xDB, bytes([0]) + bytes(QUANT[i] for i in range(64)))
    frame = struct.pack(">BHHB", 8, height, width, components)
    for c in range(components):
        frame += bytes([c + 1, ((h << 4) | v) if c == 0 else 0x11, 0])
    out += segment(0xC0, frame)
    out += segment(0xC4, bytes([0x00]) + DC_TABLE)
    out += segment(0xC4, bytes([0x10]) + AC_TABLE)
    scan = bytes([components])
    for c in range(components):
        scan += bytes([c + 1, 0x00])
    out += segment(0xDA, scan + bytes([0, 63, 0]))
    bits = BitWriter()
    predictors = [0] * components
    for my in range(0, height, mcu_h):
        for mx in range(0, width, mcu_w):
            for c in range(components):
                blocks = [(bx, by) for by in range(v) for bx in range(h)] if c == 0 else [(0, 0)]
                for bx, by in blocks:
                    if c == 0:
                        block = [[sample(0, mx + 8 * bx + x, my + 8 * by + y) for x in range(8)]
                                 for y in range(8)]
                    else:  # chroma averaged over the MCU's h x v luma blocks
                        block = [[sum(sample(c, mx + (x * h) + i, my + (y * v) + j)
                                      for i in range(h) for j in range(v)) / (h * v)
                                  for x in range(8)] for y in range(8)]
                    predictors[c] = encode_block(bits, block, predictors[c])
    return out + bits.flush() + b"\xFF\xD9"


# --- C3D ----------------------------------------------------------------------------------------

INTEL, DEC, MIPS = 84, 85, 86


class C3dWriter:
    def __init__(self, processor):
        self.p, self.b = processor, bytearray()

    def u8(self, v):
        self.b.append(v & 0xFF)

    def i8(self, v):
        self.b += struct.pack("b", v)

    def u16(self, v):
        self.b += struct.pack(">H" if self.p == MIPS else "<H", v & 0xFFFF)

    def i16(self, v):
        self.u16(v & 0xFFFF)

    def f32(self, v):
        self.b += self.float_bytes(v)

    def float_bytes(self, v):
        if self.p == MIPS:
            return struct.pack(">f", v)
        if self.p == INTEL:
            return struct.pack("<f", v)
        # VAX F (core/c3d.cpp, float_to_dec): sign, 8-bit exponent of bias 128, the fraction;
        # two little-endian words, sign and exponent first.
        if v == 0 or not math.isfinite(v):
            return bytes(4)
        m, e = math.frexp(abs(v))
        exponent = e + 128
        fraction = int(round((m * 2 - 1) * 8388608)) & 0x7FFFFF
        b1 = (0x80 if v < 0 else 0) | (exponent >> 1)
        b0 = ((exponent & 1) << 7) | (fraction >> 16)
        return bytes([b0, b1, fraction & 0xFF, (fraction >> 8) & 0xFF])

    def text(self, s):
        self.b += s.encode()

    def put_u16(self, at, v):
        self.b[at:at + 2] = struct.pack(">H" if self.p == MIPS else "<H", v)

    def pad(self):
        self.b += bytes(-len(self.b) % 512)


def c3d(frames, labels, rate=100.0, processor=INTEL, float_data=True, integer_scale=0.1,
        units="mm", first_frame=1, analog=0, label_chunk=None, extra_parameters=()):
    """frames: per frame, per marker (x, y, z) in `units` or None (unseen). analog: values per
    frame after the points (written as ramps). label_chunk: split LABELS into LABELS, LABELS2, ...
    of that many labels each. extra_parameters: (name, type, dims, bytes) in group POINT."""
    points = len(labels)
    scale = -1.0 if float_data else integer_scale
    params = C3dWriter(processor)
    params.u8(1)
    params.u8(0x50)
    params.u8(0)
    params.u8(processor)
    last = [0]

    def group(name, gid):
        params.i8(len(name))
        params.i8(-gid)
        params.text(name)
        last[0] = len(params.b)
        params.u16(3)
        params.u8(0)

    def parameter(name, gid, kind, dims, body):
        params.i8(len(name))
        params.i8(gid)
        params.text(name)
        last[0] = len(params.b)
        params.u16(0)
        start = len(params.b)
        params.i8(kind)
        params.u8(len(dims))
        for d in dims:
            params.u8(d)
        body()
        params.u8(0)
        params.put_u16(last[0], len(params.b) - start + 2)

    width = max([4] + [len(l) for l in labels])
    group("POINT", 1)
    parameter("USED", 1, 2, [], lambda: params.i16(points))
    parameter("SCALE", 1, 4, [], lambda: params.f32(scale))
    parameter("RATE", 1, 4, [], lambda: params.f32(rate))
    data_start_at = len(params.b)
    parameter("DATA_START", 1, 2, [], lambda: params.i16(0))
    parameter("FRAMES", 1, 2, [], lambda: params.u16(len(frames)))
    if units is not None:
        parameter("UNITS", 1, -1, [len(units)], lambda: params.text(units))
    chunks = [labels[i:i + label_chunk] for i in range(0, len(labels), label_chunk)] \
        if label_chunk else [labels]
    for k, chunk in enumerate(chunks):
        name = "LABELS" if k == 0 else f"LABELS{k + 1}"
        parameter(name, 1, -1, [width, len(chunk)],
                  lambda chunk=chunk: params.text("".join(l.ljust(width) for l in chunk)))
    for name, kind, dims, data in extra_parameters:
        parameter(name, 1, kind, dims, lambda data=data: params.b.extend(data))
    group("ANALOG", 2)
    parameter("USED", 2, 2, [], lambda: params.i16(analog))
    parameter("RATE", 2, 4, [], lambda: params.f32(rate * 2))
    params.put_u16(last[0], 0)
    params.pad()
    blocks = len(params.b) // 512
    params.b[2] = blocks
    data_start = 2 + blocks
    params.put_u16(data_start_at + 2 + 10 + 2 + 2, data_start)

    out = C3dWriter(processor)
    out.u8(2)
    out.u8(0x50)
    out.u16(points)
    out.u16(analog)
    out.u16(first_frame)
    out.u16(first_frame + len(frames) - 1)
    out.u16(0)
    out.f32(scale)
    out.u16(data_start)
    out.u16(2 if analog else 0)
    out.f32(rate)
    out.pad()
    out.b += params.b
    for f, frame in enumerate(frames):
        for p in frame:
            if float_data:
                for a in range(3):
                    out.f32(p[a] if p else 0.0)
                out.f32(0.0 if p else -1.0)
            else:
                for a in range(3):
                    out.i16(int(round(p[a] / integer_scale)) if p else 0)
                out.i16(0 if p else -1)
        for k in range(analog):
            if float_data:
                out.f32(float(f * analog + k))
            else:
                out.i16(f * analog + k)
    out.pad()
    return bytes(out.b)


def walk_frames(count, labels, gap=None):
    """Markers on a slow walk in mm; marker `gap` unseen in the middle frames."""
    frames = []
    for f in range(count):
        row = []
        for m, _ in enumerate(labels):
            if gap is not None and m == gap and 0 < f < count - 1:
                row.append(None)
            else:
                row.append((1000.0 + 10.0 * f + 100.0 * m, 500.0 - 50.0 * m, 1200.0 + 5.0 * m))
        frames.append(row)
    return frames


# --- TRC ----------------------------------------------------------------------------------------

def number(v):
    return f"{v:.6f}".rstrip("0").rstrip(".") if v != int(v) else str(int(v))


def trc(frames, labels, rate=100.0, units="mm", first_frame=1, name="walk.trc", blank=True,
        eol="\n", zero_unseen=False, num_frames=None):
    out = f"PathFileType\t4\t(X/Y/Z)\t{name}{eol}"
    out += ("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
            f"OrigDataStartFrame\tOrigNumFrames{eol}")
    n = len(frames) if num_frames is None else num_frames
    out += f"{number(rate)}\t{number(rate)}\t{n}\t{len(labels)}\t{units}\t{number(rate)}\t" \
           f"{first_frame}\t{n}{eol}"
    out += "Frame#\tTime" + "".join(f"\t{l}\t\t" for l in labels) + eol
    out += "\t" + "".join(f"\tX{m}\tY{m}\tZ{m}" for m in range(1, len(labels) + 1)) + eol
    if blank:
        out += eol
    for f, frame in enumerate(frames):
        out += f"{first_frame + f}\t{number(f / rate)}"
        for p in frame:
            if p is None:
                out += "\t0\t0\t0" if zero_unseen else "\t\t\t"
            else:
                out += "".join("\t" + number(v) for v in p)
        out += eol
    return out


# --- the seeds ----------------------------------------------------------------------------------

LABELS = ["head_1", "head_2", "head_3"]


def mocap_seeds():
    frames = walk_frames(4, LABELS, gap=1)
    for processor, pname in [(INTEL, "intel"), (DEC, "dec"), (MIPS, "mips")]:
        seed("fuzz_c3d", f"{pname}_float.c3d", c3d(frames, LABELS, processor=processor))
        seed("fuzz_c3d", f"{pname}_int.c3d",
             c3d(frames, LABELS, processor=processor, float_data=False, integer_scale=0.5))
    seed("fuzz_c3d", "analog.c3d", c3d(frames, LABELS, analog=4))
    seed("fuzz_c3d", "analog_int.c3d", c3d(frames, LABELS, analog=3, float_data=False))
    many = [f"M{i:02d}" for i in range(12)]
    seed("fuzz_c3d", "labels2.c3d", c3d(walk_frames(2, many), many, label_chunk=5))
    seed("fuzz_c3d", "metres_no_units.c3d",
         c3d([[(1.0, 0.5, 1.2)] * 3] * 2, LABELS, units=None))
    seed("fuzz_c3d", "units_m_first_frame_7.c3d",
         c3d([[(1.0, 0.5, 1.2)] * 3] * 2, LABELS, units="m", first_frame=7))
    seed("fuzz_c3d", "extra_parameters.c3d",
         c3d(frames, LABELS, extra_parameters=[
             ("DESCRIPTIONS", -1, [4, 3], b"headheadhead"),
             ("MATRIX", 2, [2, 2], struct.pack("<4h", 1, -2, 3, -4)),
             ("BYTES", 1, [3], b"\x01\x02\x03")]))
    seed("fuzz_c3d", "one_frame_no_points.c3d", c3d([[]], []))
    whole = c3d(frames, LABELS)  # its 192 bytes of points padded to one block
    seed("fuzz_c3d", "truncated_data.c3d", whole[:len(whole) - 512 + 100])
    seed("fuzz_c3d", "header_only.c3d", whole[:512])

    seed("fuzz_trc", "walk.trc", trc(frames, LABELS))
    seed("fuzz_trc", "walk_m_crlf.trc",
         trc([[tuple(v / 1000 for v in p) if p else None for p in f] for f in frames], LABELS,
             units="m", eol="\r\n", blank=False))
    seed("fuzz_trc", "zero_unseen_first_frame_0.trc",
         trc(frames, LABELS, zero_unseen=True, first_frame=0, rate=250.0))
    seed("fuzz_trc", "header_disagrees.trc", trc(frames, LABELS, num_frames=9, units="cm"))
    seed("fuzz_trc", "no_data.trc", trc([], LABELS))
    seed("fuzz_trc", "one_marker.trc", trc(walk_frames(3, ["a"]), ["a"], rate=60.0))


def recording_seeds():
    sensors = ("sensors:\n"
               "  - {name: head_camera, kind: camera, calibration: head_camera.yaml, body: head}\n"
               "  - {name: tof, kind: tof, calibration: tof.yaml, body: head}\n"
               "  - {name: overhead, kind: camera, calibration: overhead.yaml}\n")
    bodies = ("bodies:\n"
              "  - name: head\n"
              "    markers:\n"
              "      - {label: head_1, position: [0.27, 0.04, 0.02]}\n"
              "      - {label: head_2, position: [-0.14, 0.25, 0.05]}\n"
              "      - {label: head_3, position: [-0.17, -0.21, 0.09]}\n"
              "    sensor: head_camera\n"
              "    T_body_sensor: {translation: [0.06, -0.03, 0.09], "
              "rotation: [0.5, -0.5, 0.5, -0.5]}\n"
              "  - name: goal\n"
              "    markers:\n"
              "      - {label: goal_1, position: [0.1, 0, 0]}\n"
              "      - {label: goal_2, position: [0, 0.1, 0]}\n"
              "      - {label: goal_3, position: [-0.1, -0.1, 0]}\n")
    frames_camera = "frame,t,file\n0,0.0013,000000.png\n1,0.0346,000001.png\n2,0.0680,000002.png\n"
    frames_tof = ("frame,t,range,amplitude\n"
                  "# a comment line\n"
                  "0,0.0000,000000_range.tiff,000000_amplitude.png\n"
                  "1,0.0500,000001_range.tiff,000001_amplitude.png\n")
    joints = [f"{side}{j}" for side in ("l_", "r_") for j in
              ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")]
    robot = "t,support," + ",".join(joints) + "\n"
    for k in range(3):
        robot += f"{k * 0.8:.3f},{'left' if k % 2 == 0 else 'right'}," + \
            ",".join(f"{0.01 * (i - 6) * (k + 1):.4f}" for i in range(12)) + "\n"
    seed("fuzz_recording_csv", "frames_camera.csv", frames_camera)
    seed("fuzz_recording_csv", "frames_tof.csv", frames_tof)
    seed("fuzz_recording_csv", "frames_crlf_blank.csv",
         frames_camera.replace("\n", "\r\n") + "\r\n")
    seed("fuzz_recording_csv", "robot.csv", robot)
    seed("fuzz_recording_csv", "robot_no_joints.csv", "t,support\n0.0,left\n0.8,right\n")
    seed("fuzz_recording_yaml", "sensors.yaml", sensors)
    seed("fuzz_recording_yaml", "bodies.yaml", bodies)
    seed("fuzz_recording_yaml", "sensors_block_style.yaml",
         "sensors:\n  - name: depth\n    kind: depth\n    calibration: depth.yaml\n"
         "    body: head\n")

    mocap = trc(walk_frames(3, LABELS + ["goal_1", "goal_2", "goal_3"]),
                LABELS + ["goal_1", "goal_2", "goal_3"])
    seed("fuzz_recording", "recording.txt",
         container(sensors, ("bodies.yaml", bodies), ("mocap.trc", mocap),
                   ("head_camera/frames.csv", frames_camera), ("tof/frames.csv", frames_tof),
                   ("overhead/frames.csv", frames_camera), ("robot.csv", robot)))
    seed("fuzz_recording", "no_robot_one_sensor.txt",
         container("sensors:\n  - {name: cam, kind: camera, calibration: cam.yaml, body: head}\n",
                   ("bodies.yaml", bodies), ("mocap.trc", mocap),
                   ("cam/frames.csv", frames_camera)))

    seed("fuzz_tum", "groundtruth.txt",
         "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
         "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
         "1305031102.1858 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n"
         "1305031102.1958 1.3218 0.6264 1.6367 0.6582 0.6184 -0.2907 -0.3153\n")
    seed("fuzz_tum", "rgb.txt",
         "# color images\n# timestamp filename\n"
         "1305031102.175304 rgb/1305031102.175304.png\n"
         "1305031102.211214 rgb/1305031102.211214.png\n")
    seed("fuzz_tum", "depth_crlf.txt",
         "1305031102.160407 depth/1305031102.160407.png\r\n"
         "1305031102.194330 depth/1305031102.194330.png\r\n")


def image_seeds():
    grey = lambda x, y: ((x * 37 + y * 91) % 256,)
    rgb = lambda x, y: ((x * 40) % 256, (y * 60) % 256, ((x + y) * 25) % 256)
    seed("fuzz_image", "grey8.png", png(5, 4, 0, 8, grey))
    seed("fuzz_image", "grey16_depth.png",
         png(4, 3, 0, 16, lambda x, y: (0 if x == y else 5000 + 250 * x + 1000 * y,)))
    seed("fuzz_image", "grey1.png", png(9, 3, 0, 1, lambda x, y: ((x + y) % 2,)))
    seed("fuzz_image", "rgb8.png", png(6, 5, 2, 8, rgb))
    seed("fuzz_image", "rgb16.png", png(3, 2, 2, 16, lambda x, y: (x * 20000, y * 30000, 65535)))
    seed("fuzz_image", "rgba8.png", png(4, 4, 6, 8, lambda x, y: rgb(x, y) + (200,)))
    seed("fuzz_image", "grey_alpha8.png", png(3, 3, 4, 8, lambda x, y: (x * 80, 255 - y * 80)))
    seed("fuzz_image", "palette8.png",
         png(4, 2, 3, 8, lambda x, y: ((x + y) % 3,),
             palette=[(255, 0, 0), (0, 255, 0), (0, 0, 255)]))
    seed("fuzz_image", "rgb8_interlaced.png", png(9, 9, 2, 8, rgb, interlace=True))
    seed("fuzz_image", "grey8.pgm", pnm(5, 5, 4, 255, [(i * 13) % 256 for i in range(20)],
                                        comment="made by make_corpus.py"))
    seed("fuzz_image", "grey16.pgm", pnm(5, 3, 2, 65535, [i * 9000 for i in range(6)]))
    seed("fuzz_image", "grey_ascii.pgm", pnm(2, 4, 3, 15, [i for i in range(12)]))
    seed("fuzz_image", "rgb.ppm", pnm(6, 2, 2, 255, [(i * 17) % 256 for i in range(12)]))
    seed("fuzz_image", "rgb_ascii.ppm", pnm(3, 2, 1, 255, [0, 128, 255, 255, 0, 128]))
    seed("fuzz_image", "bits_ascii.pbm", pnm(1, 3, 2, 1, [1, 0, 1, 0, 1, 0]))
    seed("fuzz_image", "bits.pbm", pnm(4, 10, 2, 1, [(i // 3) % 2 for i in range(20)]))
    range_m = [1.5 + 0.01 * i for i in range(12)]
    range_m[5] = float("nan")
    seed("fuzz_image", "range_f32_le.tiff", tiff(4, 3, 1, 32, 3, floats(range_m)))
    seed("fuzz_image", "range_f32_be_strips.tiff",
         tiff(4, 3, 1, 32, 3, floats(range_m, True), big_endian=True, rows_per_strip=1))
    seed("fuzz_image", "u16_packbits.tiff",
         tiff(5, 2, 1, 16, 1, struct.pack("<10H", *range(0, 10000, 1000)), compression=32773))
    seed("fuzz_image", "rgb8.tiff", tiff(3, 2, 3, 8, 1, bytes(range(0, 180, 10))))
    seed("fuzz_image", "grey.jpg",
         jpeg(16, 16, lambda x, y: ((x * 16 + y * 4) % 256,) * 3))
    seed("fuzz_image", "colour_444.jpg", jpeg(13, 9, rgb, colour=True))
    seed("fuzz_image", "colour_420.jpg", jpeg(16, 16, rgb, colour=True, luma_sampling=(2, 2)))

    seed("fuzz_ply", "points.ply",
         b"ply\nformat binary_little_endian 1.0\ncomment stepmap map depth\n"
         b"element vertex 000000000003\nproperty float x\nproperty float y\nproperty float z\n"
         b"end_header\n" + floats([0.1, 0.2, 0.0, 1.0, -1.0, 0.05, 2.5, 0.0, 0.3]))
    seed("fuzz_ply", "empty.ply",
         b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
         b"property float y\nproperty float z\nend_header\n")
    seed("fuzz_ply", "ascii.ply",
         b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
         b"property float z\nend_header\n0 0 0\n")
    seed("fuzz_ply", "extra_property.ply",
         b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
         b"property float y\nproperty float z\nproperty uchar red\nend_header\n" +
         floats([1, 2, 3]) + b"\x07")


def map_seeds():
    yaml = ("image: map.pgm\nresolution: 0.05\norigin: [-1.0, -0.5, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")
    values = [254, 254, 0, 205, 254, 0, 0, 205, 254, 254, 250, 205]
    seed("fuzz_occupancy_map", "pgm.txt", container(yaml, ("map.pgm", pnm(5, 4, 3, 255, values))))
    seed("fuzz_occupancy_map", "png_negate.txt",
         container(yaml.replace("map.pgm", "map.png").replace("negate: 0", "negate: 1"),
                   ("map.png", png(4, 3, 0, 8, lambda x, y: (values[y * 4 + x],)))))
    seed("fuzz_occupancy_map", "ascii_pgm_defaults.txt",
         container("image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n",
                   ("map.pgm", pnm(2, 2, 2, 255, [0, 254, 205, 100]))))
    seed("fuzz_occupancy_map", "no_image_file.txt", yaml)

    heights = [0.0, 0.02, float("nan"), 0.15, 0.15, 0.0]
    hyaml = ("image: height.tiff\nresolution: 0.02\norigin: [0.5, -0.25, 0.0]\n"
             "layers:\n  height: height.tiff\n  count: count.tiff\n")
    seed("fuzz_height_map", "layers.txt",
         container(hyaml, ("height.tiff", tiff(3, 2, 1, 32, 3, floats(heights)))))
    seed("fuzz_height_map", "image_only_be.txt",
         container("image: height.tiff\nresolution: 0.05\norigin: [0, 0, 0]\n",
                   ("height.tiff", tiff(2, 3, 1, 32, 3, floats(heights, True), big_endian=True))))
    seed("fuzz_height_map", "not_float.txt",
         container(hyaml, ("height.tiff", tiff(3, 2, 1, 16, 1, struct.pack("<6H", *range(6))))))


CALIBRATION = """%YAML:1.0
---
calibration_time: "2026-12-24 10:00:00"
nframes: 3
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5000000000000001e-02
flags: 2
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3591573396163199e+02, 0., 3.4228315473308373e+02, 0.,
       5.3591573396163199e+02, 2.3557082909788173e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.6637260909660682e-01, -3.8588898922304653e-02,
       1.7831947042852964e-03, -2.8122100441115472e-04,
       2.3839153080878486e-01 ]
avg_reprojection_error: 3.9253346420715987e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 1.92965463e-01, 1.18204820e+00, 1.82935402e-01 ]
"""


def calibration_seeds():
    seed("fuzz_calibration", "camera.yaml", CALIBRATION)
    seed("fuzz_calibration", "floor_pose.yaml", CALIBRATION + """T_world_cam: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., 0.5, 0., -1., 0., 0.25, 0., 0., -1., 2.5, 0., 0., 0., 1. ]
floor_reprojection_error: 2.1e-01
""")
    seed("fuzz_calibration", "tof.yaml", """%YAML:1.0
---
image_width: 176
image_height: 144
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 148.2, 0., 88.1, 0., 148.9, 71.6, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -0.8, 0.6, 0., 0. ]
avg_reprojection_error: 0.3
offset_mask: tof_offsets.tiff
offset_valid_interval: !!opencv-matrix
   rows: 2
   cols: 1
   dt: d
   data: [ 0.5, 4.5 ]
depth_scale: 1000.
""")
    seed("fuzz_calibration", "rational8.yaml", """%YAML:1.0
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 300, 0, 160, 0, 300, 120, 0, 0, 1 ]
distortion_coefficients: !!opencv-matrix
   rows: 8
   cols: 1
   dt: d
   data: [ 0.1, -0.2, 0.001, 0.002, 0.05, 0.01, 0.02, 0.003 ]
""")
    seed("fuzz_calibration", "camera.xml", """<?xml version="1.0"?>
<opencv_storage>
<image_width>640</image_width>
<image_height>480</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>500. 0. 320. 0. 500. 240. 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>0. 0. 0. 0. 0.</data></distortion_coefficients>
</opencv_storage>
""")
    seed("fuzz_calibration", "camera.json", """{
    "image_width": 640,
    "image_height": 480,
    "camera_matrix": {
        "type_id": "opencv-matrix",
        "rows": 3,
        "cols": 3,
        "dt": "d",
        "data": [ 500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0 ]
    },
    "distortion_coefficients": {
        "type_id": "opencv-matrix",
        "rows": 1,
        "cols": 5,
        "dt": "d",
        "data": [ 0.0, 0.0, 0.0, 0.0, 0.0 ]
    }
}
""")

    seed("fuzz_colour_classes", "classes.yaml", """classes:
  - name: red_patch
    y: [78, 96]
    u: [99, 138]
    v: [120, 230]
    display: [190, 39, 39]
  - name: blue_box
    y: [20, 90]
    u: [140, 200]
    v: [60, 120]
""")
    seed("fuzz_colour_classes", "flow.yaml",
         "classes: [{name: a, y: [0, 255], u: [0, 255], v: [0, 255], display: [0, 0, 0]}]\n")

    seed("fuzz_robot", "robot.yaml", """name: small_biped
foot: {length: 0.16, width: 0.09}
stance_width: 0.1
step_over_height: 0.02
max_step_up: 0.015
max_step_down: 0.015
max_foothold_spread: 0.005
step_cycle_s: 0.6
steps:
  - [0.0, -0.1, 0]
  - [0.04, -0.1, 0]
  - [0.02, -0.12, 10]
  - [-0.02, -0.1, -10]
chain: {hip_width: 0.1, thigh: 0.1, shin: 0.1, ankle_height: 0.045, pelvis_height: 0.33,
        head_height: 0.5}
""")
    seed("fuzz_robot", "no_chain.yaml", """foot:
  length: 0.24
  width: 0.14
stance_width: 0.19
step_over_height: 0.15
max_step_up: 0.15
max_step_down: 0.15
max_foothold_spread: 0.01
step_cycle_s: 0.8
steps: [[0.2, -0.19, 0], [0.1, -0.24, -15]]
""")

    for name, text in [("grid", "0,0,4,3,0.02"), ("grid_negative", "-2.5,-1.25,5,2.5,0.05"),
                       ("grid_exponent", "1e-3,+2,1E1,0.5,1e-2"), ("stance", "1,2,0.5"),
                       ("stance_right", "-0.25,0.75,-3.14159,right"),
                       ("stance_left", "0,0,0,left"), ("board", "9x6"), ("board_upper", "13X12"),
                       ("grid_huge", "0,0,1e308,1e308,1e-308")]:
        seed("fuzz_arguments", name + ".txt", text)


def case_file(kernel, seed_value, numbers, blobs):
    """A conformance case file (conformance/case_file.h): header lines, then the blobs."""
    lines = ["stepmap-conformance-case 1", f"kernel {kernel}", f"seed {seed_value}"]
    for name, values in sorted(numbers.items()):
        lines.append(" ".join(["number", name, str(len(values))] + [repr(float(v)) for v in values]))
    for name, data in sorted(blobs.items()):
        lines.append(f"blob {name} {len(data)}")
    lines.append("data")
    return ("\n".join(lines) + "\n").encode() + b"".join(data for _, data in sorted(blobs.items()))


def conformance_seeds():
    points = struct.pack("<8f", 0.01, 0.02, 0.1, 1.0, 0.03, 0.01, -0.2, 1.0)
    seed("fuzz_case_file", "merge_heights.case",
         case_file("merge_heights", 12345,
                   {"grid": [0, 0, 0.02, 4, 3], "cumulative": [1], "median": [1, 5],
                    "native_float": [0], "frames": [1]},
                   {"input.points.1": points}))
    seed("fuzz_case_file", "camera_numbers.case",
         case_file("warp_ground", 7,
                   {"camera": [8, 6, 6, 6, 3.5, 2.5, -0.1, 0.01, 0, 0, 0, 0, 0, 0],
                    "T_world_cam": [1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 1.2, 0, 0, 0, 1],
                    "grid": [-0.5, -0.5, 0.1, 10, 10], "config": []},
                   {"input.image": bytes(range(144))}))
    seed("fuzz_case_file", "empty_blob.case", case_file("k", 0, {"e": []}, {"a": b""}))


def real_seeds(data):
    """Seeds cut from the real test data; returns False when it is not there."""
    mocap = data / "mocap"
    if not mocap.is_dir():
        return False

    def cut_c3d(path, keep):
        b = bytearray(path.read_bytes())
        processor = b[(b[0] - 1) * 512 + 3]
        e = ">" if processor == MIPS else "<"
        points, analog, first = struct.unpack(e + "3H", b[2:8])
        scale = struct.unpack(e + "f", b[12:16])[0] if processor != DEC else -1.0
        data_start = struct.unpack(e + "H", b[16:18])[0]
        frame_bytes = (points * 4 + analog) * (4 if scale < 0 else 2)
        b[8:10] = struct.pack(e + "H", first + keep - 1)
        return bytes(b[:(data_start - 1) * 512 + keep * frame_bytes])

    def cut_trc(path, keep):
        lines = path.read_bytes().split(b"\n")
        data_rows = [i for i, l in enumerate(lines) if i >= 5 and l.strip()]
        end = data_rows[keep - 1] + 1
        head = lines[2].split(b"\t")
        head[2] = str(keep).encode()
        if len(head) > 7:
            head[7] = str(keep).encode() + (b"\r" if head[7].endswith(b"\r") else b"")
        return b"\n".join(lines[:2] + [b"\t".join(head)] + lines[3:end]) + b"\n"

    seed("fuzz_c3d", "real_res16bits_2frames.c3d",
         cut_c3d(mocap / "motion-analysis" / "Res16bits.c3d", 2))
    seed("fuzz_c3d", "real_test_walking_3frames.c3d",
         cut_c3d(mocap / "opensim" / "test_walking.c3d", 3))
    seed("fuzz_trc", "real_res16bits_3frames.trc",
         cut_trc(mocap / "motion-analysis" / "Res16bits.trc", 3))
    seed("fuzz_trc", "real_test_walking_3frames.trc",
         cut_trc(mocap / "opensim" / "test_walking.trc", 3))

    pgm = (data / "maps" / "willow-garage" / "willow-full.pgm").read_bytes()
    fields, pos = [], 2
    while len(fields) < 3:  # width, height, maxval after "P5", with blanks and comments
        while pgm[pos:pos + 1].isspace() or pgm[pos:pos + 1] == b"#":
            if pgm[pos:pos + 1] == b"#":
                pos = pgm.index(b"\n", pos)
            pos += 1
        end = pos
        while pgm[end:end + 1].isdigit():
            end += 1
        fields.append(int(pgm[pos:end]))
        pos = end
    width, height, _ = fields
    pixels = pgm[pos + 1:]
    x0, y0 = 144, 288  # the top-left pixel: a crop with walls (0), free (254) and unknown (205)
    crop = b"".join(pixels[(y0 + y) * width + x0:(y0 + y) * width + x0 + 64] for y in range(64))
    seed("fuzz_occupancy_map", "real_willow_crop.txt",
         container(f"image: willow.pgm\nresolution: 0.1\n"
                   f"origin: [{x0 * 0.1:.1f}, {(height - y0 - 64) * 0.1:.1f}, 0.0]\nnegate: 0\n"
                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
                   ("willow.pgm", b"P5\n64 64\n255\n" + crop)))
    seed("fuzz_image", "real_willow_crop.pgm", b"P5\n64 64\n255\n" + crop)

    intrinsics = data / "calibration" / "opencv-chessboard-9x6" / "left_intrinsics.yml"
    seed("fuzz_calibration", "real_left_intrinsics.yml", intrinsics.read_bytes())
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=pathlib.Path, default=REPO / "tests" / "data",
                        help="the real files (default: tests/data)")
    args = parser.parse_args()
    mocap_seeds()
    recording_seeds()
    image_seeds()
    map_seeds()
    calibration_seeds()
    conformance_seeds()
    have_real = real_seeds(args.data)
    if not have_real:
        print(f"make_corpus: no {args.data}: the real_* seeds are left as they are",
              file=sys.stderr)
    total = 0
    for target in sorted(seeds):
        folder = CORPUS / target
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.iterdir():
            if old.is_file() and (have_real or not old.name.startswith("real_")):
                old.unlink()
        for name, data in sorted(seeds[target].items()):
            (folder / name).write_bytes(data)
        files = [f for f in folder.iterdir() if f.is_file()]
        size = sum(f.stat().st_size for f in files)
        total += size
        print(f"make_corpus: {target}: {len(files)} seeds, {size} bytes")
        regressions = HERE / "regressions" / target
        regressions.mkdir(parents=True, exist_ok=True)
        if not any(regressions.iterdir()):
            (regressions / ".gitkeep").write_bytes(b"")
    print(f"make_corpus: {total} bytes in all")


if __name__ == "__main__":
    main()
