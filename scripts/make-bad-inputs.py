#!/usr/bin/env python3
"""Regenerates testdata/bad/: small malformed image files for the bad-input
tests (tests/cli/test_cli_bad_input.cpp).

Python standard library only. Deterministic: every file is built from fixed
parameters and a fixed pseudo-random sequence; the only outside dependency is
the zlib the interpreter links (compressed streams may differ between zlib
versions, which does not change what each file is).

    python3 scripts/make-bad-inputs.py            # writes testdata/bad/
    python3 scripts/make-bad-inputs.py --out DIR  # writes elsewhere
    python3 scripts/make-bad-inputs.py --good --out DIR  # plus the intact bases

testdata/bad/README.md describes every file; keep it in step with this script.
"""

import argparse
import os
import struct
import zlib

W = H = 32  # size of the generated base images (1024 texels)


def texels(w=W, h=H):
    """A deterministic grey ramp plus noise (so deflate output is not tiny)."""
    state = 12345
    out = bytearray()
    for y in range(h):
        for x in range(w):
            state = (1103515245 * state + 12345) & 0x7FFFFFFF
            out.append(((x * 4 + y * 3) + (state >> 16) % 8) & 0xFF)
    return bytes(out)


def flip(data, positions, mask=0x5A):
    b = bytearray(data)
    for p in positions:
        b[p] ^= mask
    return bytes(b)


# --- PNG -------------------------------------------------------------------

PNG_SIG = b"\x89PNG\r\n\x1a\n"


def chunk(kind, payload, crc=None):
    if crc is None:
        crc = zlib.crc32(kind + payload) & 0xFFFFFFFF
    return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", crc)


def ihdr(w, h, depth=8, colour=0):
    return chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour, 0, 0, 0))


def png_grey(w=W, h=H):
    raw = texels(w, h)
    rows = b"".join(b"\x00" + raw[y * w:(y + 1) * w] for y in range(h))
    return PNG_SIG + ihdr(w, h) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


def idat_span(png):
    """(start, end) of the first IDAT payload in a PNG byte string."""
    pos = len(PNG_SIG)
    while pos < len(png):
        (n,) = struct.unpack(">I", png[pos:pos + 4])
        if png[pos + 4:pos + 8] == b"IDAT":
            return pos + 8, pos + 8 + n
        pos += 12 + n
    raise ValueError("no IDAT")


def png_bitflip_crc():
    """One bit of the stored IDAT CRC flipped: the data is intact, the CRC does not match."""
    png = png_grey()
    _, b = idat_span(png)
    return flip(png, [b + 3], mask=0x01)


def png_bitflip_idat():
    """IDAT payload bytes flipped, the stored CRC left as it was (CRC mismatch and bad zlib)."""
    png = png_grey()
    a, b = idat_span(png)
    mid = (a + b) // 2
    return flip(png, [mid, mid + 7, mid + 31])


def png_bitflip_zlib():
    """IDAT payload bytes flipped and the CRC recomputed: only the zlib stream is bad."""
    png = png_grey()
    a, b = idat_span(png)
    mid = (a + b) // 2
    payload = flip(png[a:b], [mid - a, mid - a + 7, mid - a + 31])
    return png[:a - 8] + chunk(b"IDAT", payload) + png[b + 4:]


def png_header_only(w, h):
    """A valid IHDR (correct CRC) claiming w x h, then one tiny IDAT and IEND."""
    one_row = zlib.compress(b"\x00" * 17, 9)
    return PNG_SIG + ihdr(w, h) + chunk(b"IDAT", one_row) + chunk(b"IEND", b"")


# --- TGA -------------------------------------------------------------------


def tga_grey(w=W, h=H):
    # uncompressed grey (type 3), 8 bpp, origin top-left (descriptor bit 5)
    header = struct.pack("<BBBHHBHHHHBB", 0, 0, 3, 0, 0, 0, 0, 0, w, h, 8, 0x20)
    return header + texels(w, h)


def tga_rle_grey(w=W, h=H):
    # RLE grey (type 11): raw packets of up to 128 texels
    header = struct.pack("<BBBHHBHHHHBB", 0, 0, 11, 0, 0, 0, 0, 0, w, h, 8, 0x20)
    raw = texels(w, h)
    body = bytearray()
    for i in range(0, len(raw), 128):
        run = raw[i:i + 128]
        body.append(len(run) - 1)  # raw packet, count - 1
        body += run
    return header + bytes(body)


# --- TIFF ------------------------------------------------------------------


def tiff_grey(compression, w=W, h=H):
    """Little-endian, one strip, 8-bit BlackIsZero. compression 1 = none, 8 = deflate."""
    data = texels(w, h)
    if compression == 8:
        data = zlib.compress(data, 9)
    entries = [
        (256, 4, 1, w),  # ImageWidth, LONG
        (257, 4, 1, h),  # ImageLength
        (258, 3, 1, 8),  # BitsPerSample, SHORT
        (259, 3, 1, compression),  # Compression
        (262, 3, 1, 1),  # PhotometricInterpretation: BlackIsZero
        (273, 4, 1, 0),  # StripOffsets (filled below)
        (277, 3, 1, 1),  # SamplesPerPixel
        (278, 4, 1, h),  # RowsPerStrip
        (279, 4, 1, len(data)),  # StripByteCounts
        (284, 3, 1, 1),  # PlanarConfiguration: contiguous
    ]
    ifd_size = 2 + 12 * len(entries) + 4
    strip_offset = 8 + ifd_size
    out = bytearray(b"II*\x00" + struct.pack("<I", 8))
    out += struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        if tag == 273:
            value = strip_offset
        if kind == 3:
            out += struct.pack("<HHIHH", tag, kind, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, kind, count, value)
    out += struct.pack("<I", 0)
    assert len(out) == strip_offset
    return bytes(out + data), strip_offset


# --- OpenEXR ---------------------------------------------------------------


def exr_attr(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def exr_zip_pack(raw):
    """OpenEXR ZIP compression: byte interleave, delta predictor, zlib."""
    n = len(raw)
    t = bytearray(n)
    half = (n + 1) // 2
    t[0:half] = raw[0::2]
    t[half:] = raw[1::2]
    prev = t[0]
    for i in range(1, n):
        cur = t[i]
        t[i] = (cur - prev + 128 + 256) & 0xFF
        prev = cur
    return zlib.compress(bytes(t), 9)


def exr_float_y(compression, w=16, h=16):
    """Scanline EXR, one FLOAT channel "Y". compression 0 = none, 3 = ZIP (16 lines)."""
    chlist = b"Y\0" + struct.pack("<iB3xii", 2, 0, 1, 1) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = b"\x76\x2f\x31\x01" + struct.pack("<I", 2)
    header += exr_attr("channels", "chlist", chlist)
    header += exr_attr("compression", "compression", bytes([compression]))
    header += exr_attr("dataWindow", "box2i", box)
    header += exr_attr("displayWindow", "box2i", box)
    header += exr_attr("lineOrder", "lineOrder", b"\0")
    header += exr_attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
    header += exr_attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
    header += exr_attr("screenWindowWidth", "float", struct.pack("<f", 1.0))
    header += b"\0"
    vals = texels(w, h)
    lines = [b"".join(struct.pack("<f", vals[y * w + x] / 255.0) for x in range(w)) for y in range(h)]
    per_chunk = 16 if compression == 3 else 1
    chunks = []
    for y0 in range(0, h, per_chunk):
        raw = b"".join(lines[y0:y0 + per_chunk])
        data = exr_zip_pack(raw) if compression == 3 else raw
        if len(data) >= len(raw):
            data = raw  # EXR stores a block raw when compression does not help
        chunks.append(struct.pack("<ii", y0, len(data)) + data)
    table_size = 8 * len(chunks)
    offset = len(header) + table_size
    table = b""
    for c in chunks:
        table += struct.pack("<Q", offset)
        offset += len(c)
    return header + table + b"".join(chunks), len(header) + table_size


# --- hostile inputs (issue 7) ---------------------------------------------
#
# Everything below builds the hostile-input additions: headers that claim
# absurd sizes or channel counts, odd but legal PNGs (valid_*: must be
# accepted), polar maps with tampered metadata (polarmeta_*), more formats
# (JPEG, BMP, DDS) and absurd batch manifests (manifest_*).


def lcg_bytes(n, seed):
    """n deterministic pseudo-random bytes (the same LCG as texels())."""
    state = seed
    out = bytearray()
    for _ in range(n):
        state = (1103515245 * state + 12345) & 0x7FFFFFFF
        out.append((state >> 16) & 0xFF)
    return bytes(out)


def grey16(w, h):
    """16-bit grey samples (big-endian) from the 8-bit ramp, with fine detail."""
    return b"".join(struct.pack(">H", v * 257 + (i * 37) % 251) for i, v in enumerate(texels(w, h)))


def png_rows(raw, row_bytes, h):
    return b"".join(b"\x00" + raw[y * row_bytes:(y + 1) * row_bytes] for y in range(h))


def text_chunk(key, value):
    return chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1"))


def png_simple(w, h, depth, colour, raw, bpp, extra_before=b"", plte=b""):
    """A valid non-interlaced PNG: IHDR, extra chunks, PLTE, one IDAT, IEND."""
    idat = chunk(b"IDAT", zlib.compress(png_rows(raw, w * bpp, h), 9))
    return PNG_SIG + ihdr(w, h, depth, colour) + extra_before + plte + idat + chunk(b"IEND", b"")


def png_palette(w=W, h=H):
    """8-bit palette PNG, 256 distinct colours (valid: OIIO expands it to RGB)."""
    pal = b"".join(bytes([i, (i * 3) & 0xFF, 255 - i]) for i in range(256))
    return png_simple(w, h, 8, 3, texels(w, h), 1, plte=chunk(b"PLTE", pal))


def png_grey_alpha(w=W, h=H):
    """8-bit grey + alpha (colour type 4), alpha varying."""
    raw = b"".join(bytes([v, 255 - v // 2]) for v in texels(w, h))
    return png_simple(w, h, 8, 4, raw, 2)


def png_odd_chunks16(w=W, h=H):
    """16-bit grey, legal but unusual chunk layout: many tEXt/zTXt/iTXt and a
    private ancillary chunk before the image data, the zlib stream split over
    many IDAT chunks (a zero-length one among them), more text after the image
    data. Every chunk is where the PNG spec allows it (IDATs consecutive)."""
    out = PNG_SIG + ihdr(w, h, 16, 0)
    for i in range(12):
        out += text_chunk("Comment%d" % i, "note %d before the image data" % i)
    out += chunk(b"zTXt", b"Title\0\0" + zlib.compress(b"zTXt before IDAT", 9))
    out += chunk(b"iTXt", b"Author\0\0\0en\0Autor\0" + "ohne Gew\u00e4hr".encode("utf-8"))
    out += chunk(b"prVt", b"private ancillary chunk: decoders skip it")
    stream = zlib.compress(png_rows(grey16(w, h), w * 2, h), 9)
    pieces = [stream[:1], b"", stream[1:7]] + [stream[i:i + 97] for i in range(7, len(stream), 97)]
    for piece in pieces:
        out += chunk(b"IDAT", piece)
    out += text_chunk("Comment", "after the image data")
    out += chunk(b"zTXt", b"Disclaimer\0\0" + zlib.compress(b"zTXt after IDAT", 9))
    return out + chunk(b"IEND", b"")


ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def png_adam7_16(w=W, h=H):
    """16-bit grey, Adam7 interlaced (legal, less common)."""
    raw = grey16(w, h)
    data = b""
    for x0, y0, dx, dy in ADAM7:
        xs, ys = range(x0, w, dx), range(y0, h, dy)
        if not xs or not ys:
            continue
        for y in ys:
            data += b"\x00" + b"".join(raw[(y * w + x) * 2:(y * w + x) * 2 + 2] for x in xs)
    hdr = chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 1))
    return PNG_SIG + hdr + chunk(b"IDAT", zlib.compress(data, 9)) + chunk(b"IEND", b"")


def png_ztxt_bomb():
    """Valid 16x16 grey PNG with a zTXt chunk that inflates 3 KB to 3 MB."""
    ztxt = chunk(b"zTXt", b"Comment\0\0" + zlib.compress(b"A" * 3000000, 9))
    return png_simple(16, 16, 8, 0, texels(16, 16), 1, extra_before=ztxt)


def png_bomb_header():
    """IHDR claims 32768x32767 grey (just under the 2^30 default --max-pixels,
    so the header check passes), then 3 KB of zlib zeros: 3 MB of a 1 GB image."""
    stream = zlib.compress(b"\x00" * 3000000, 9)
    return PNG_SIG + ihdr(32768, 32767) + chunk(b"IDAT", stream) + chunk(b"IEND", b"")


def png_idat_split_by_text():
    """16-bit grey whose IDAT chunks are separated by a tEXt chunk: illegal
    (IDATs must be consecutive); libpng stops at the tEXt, the image data is
    incomplete."""
    stream = zlib.compress(png_rows(grey16(W, H), W * 2, H), 9)
    mid = len(stream) // 2
    return (PNG_SIG + ihdr(W, H, 16, 0) + chunk(b"IDAT", stream[:mid]) +
            text_chunk("Comment", "between IDATs") + chunk(b"IDAT", stream[mid:]) + chunk(b"IEND", b""))


def png_text_before_ihdr():
    """A tEXt chunk before IHDR (illegal: IHDR must come first)."""
    good = png_grey()
    return PNG_SIG + text_chunk("Comment", "before IHDR") + good[len(PNG_SIG):]


def png_missing_plte():
    """Palette colour type without a PLTE chunk (illegal)."""
    return png_simple(W, H, 8, 3, texels(), 1)


def png_bad_bit_depth():
    """IHDR with bit depth 7 (grey allows 1, 2, 4, 8, 16), CRC valid."""
    return png_simple(W, H, 7, 0, texels(), 1)


def png_bad_filter():
    """Row filter byte 7 in row 5 (filter types are 0-4), zlib and CRC valid."""
    rows = bytearray(png_rows(texels(), W, H))
    rows[5 * (W + 1)] = 7
    return PNG_SIG + ihdr(W, H) + chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b"")


def png_huge_chunk():
    """After IHDR, a tEXt chunk whose length field claims 2^31 - 1 bytes."""
    good = png_grey()
    claim = struct.pack(">I", 0x7FFFFFFF) + b"tEXt" + b"Comment\0only a few bytes follow"
    return good[:len(PNG_SIG) + 25] + claim


def polar_codes(w, h, centre, spread, seed):
    """Deterministic angle codes around `centre` (a gentle normal map)."""
    noise = lcg_bytes(2 * w * h, seed)
    return [centre + (noise[i] - 128) * spread // 128 for i in range(2 * w * h)]


POLAR_PARAMETERIZATION = "a=atan2(Ny,hypot(Nx,Nz)) b=atan2(Nx,Nz)"
POLAR_MAPPING = ("angle=index*2pi/table_size; a: index=code-2^(bits-1); b: index=code-2^(bits-1) "
                 "(b_range 180) or 2*code (b_range 360); float: radians")


def polar_keys(bits="16", table_size="131072", b_range="180", version="1", frame="y-up"):
    """The bumpkit:polar:* metadata, in the order bumpkit writes it."""
    return [("bumpkit:polar:version", version),
            ("bumpkit:polar:parameterization", POLAR_PARAMETERIZATION),
            ("bumpkit:polar:bits", bits),
            ("bumpkit:polar:b_range", b_range),
            ("bumpkit:polar:table_size", table_size),
            ("bumpkit:polar:mapping", POLAR_MAPPING),
            ("bumpkit:polar:frame", frame),
            ("bumpkit:polar:source_y", "up")]


def png_polar(keys, codes=None, channels=2, w=8, h=8):
    """A 16-bit polar map PNG (grey + alpha = a, b codes) with the given text
    metadata; `codes` default: valid 16-bit codes near +Z."""
    if codes is None:
        codes = polar_codes(w, h, 32768, 3000, 777)
    samples = []
    for i in range(w * h):
        px = codes[2 * i:2 * i + 2]
        samples += px + [32768] * (channels - 2)
    raw = b"".join(struct.pack(">H", v) for v in samples)
    text = b"".join(text_chunk(k, v) for k, v in keys)
    colour = {2: 4, 3: 2}[channels]
    return png_simple(w, h, 16, colour, raw, 2 * channels, extra_before=text)


def without(keys, name):
    return [(k, v) for k, v in keys if k != name]


def exr_file(channels, w, h, compression=0, values=None, extra=(), window=None, raw_chunks=True):
    """Uncompressed scanline EXR with FLOAT channels (sorted names) and extra
    string attributes; `values(c, x, y)` -> float32 bit pattern (int)."""
    chlist = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in channels)
    box = struct.pack("<iiii", *(window or (0, 0, w - 1, h - 1)))
    header = b"\x76\x2f\x31\x01" + struct.pack("<I", 2)
    for name, value in extra:
        header += exr_attr(name, "string", value.encode())
    header += exr_attr("channels", "chlist", chlist + b"\0")
    header += exr_attr("compression", "compression", bytes([compression]))
    header += exr_attr("dataWindow", "box2i", box)
    header += exr_attr("displayWindow", "box2i", box)
    header += exr_attr("lineOrder", "lineOrder", b"\0")
    header += exr_attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
    header += exr_attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
    header += exr_attr("screenWindowWidth", "float", struct.pack("<f", 1.0))
    header += b"\0"
    if values is None:
        return header
    chunks = []
    for y in range(h):
        line = b"".join(struct.pack("<I", values(c, x, y)) for c in range(len(channels)) for x in range(w))
        chunks.append(struct.pack("<ii", y, len(line)) + line)
    offset = len(header) + 8 * len(chunks)
    table = b""
    for c in chunks:
        table += struct.pack("<Q", offset)
        offset += len(c)
    return header + table + b"".join(chunks)


def f32_bits(v):
    return struct.unpack("<I", struct.pack("<f", v))[0]


def exr_polar_float(nan=False):
    """A 4x4 float polar map (latitude, longitude in radians) with its
    metadata; with nan=True one latitude is a quiet NaN."""
    def values(c, x, y):
        if nan and (c, x, y) == (0, 2, 1):
            return 0x7FC00000
        return f32_bits(0.01 * (x - y) if c == 0 else 0.02 * (x + y))
    keys = polar_keys(bits="float", table_size="0", b_range="360")
    return exr_file(["latitude", "longitude"], 4, 4, values=values, extra=keys)


def exr_huge_chlist():
    """The channels attribute's size field claims 2^31 - 1 bytes."""
    head = b"\x76\x2f\x31\x01" + struct.pack("<I", 2)
    return head + b"channels\0chlist\0" + struct.pack("<i", 0x7FFFFFFF) + b"Y\0" + struct.pack("<iB3xii", 2, 0, 1, 1)


def exr_many_channels(n=150):
    """A header declaring n FLOAT channels over 16x16 and no pixel data."""
    return exr_file(["c%03d" % i for i in range(n)], 16, 16)


def exr_huge_window():
    """dataWindow (0,0)-(2^31-2, 2^31-2): 4.6e18 texels, header only."""
    return exr_file(["Y"], 1, 1, window=(0, 0, 0x7FFFFFFE, 0x7FFFFFFE))


def exr_inverted_window():
    """dataWindow with xMax < xMin and yMax < yMin, header only."""
    return exr_file(["Y"], 1, 1, window=(15, 15, 0, 0))


def exr_bad_compression():
    """A 16x16 float Y EXR whose compression attribute is 42 (there are 10)."""
    good = exr_file(["Y"], 16, 16, values=lambda c, x, y: f32_bits(x / 16.0))
    at = good.index(b"compression\0compression\0") + len(b"compression\0compression\0") + 4
    return good[:at] + b"\x2a" + good[at + 1:]


def exr_huge_chunk():
    """A 16x16 float Y EXR whose first scanline chunk claims 2^31 - 16 data bytes."""
    good = exr_file(["Y"], 16, 16, values=lambda c, x, y: f32_bits(y / 16.0))
    first = good.index(struct.pack("<ii", 0, 64))
    return good[:first + 4] + struct.pack("<i", 0x7FFFFFF0) + good[first + 8:]


def tiff_file(entries, data, ifd_offset=None):
    """Little-endian TIFF, one IFD right after the header, one strip after it.
    entries: (tag, type, count, value); tag 273 (StripOffsets) is filled in
    unless its value is not None."""
    entries = sorted(entries)
    strip_offset = 8 + 2 + 12 * len(entries) + 4
    out = bytearray(b"II*\x00" + struct.pack("<I", 8 if ifd_offset is None else ifd_offset))
    out += struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        if tag == 273 and value is None:
            value = strip_offset
        if kind == 3:
            out += struct.pack("<HHIHH", tag, kind, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, kind, count, value)
    out += struct.pack("<I", 0)
    return bytes(out + data)


def tiff_entries(w, h, spp=(3, 1), strip=None, nbytes=16, bits=8):
    """Baseline grey tags; spp = (type, value) of SamplesPerPixel."""
    return [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, bits), (259, 3, 1, 1), (262, 3, 1, 1),
            (273, 4, 1, strip), (277, spp[0], 1, spp[1]), (278, 4, 1, h), (279, 4, 1, nbytes),
            (284, 3, 1, 1)]


def jpeg_grey(w=64, h=64):
    """A baseline greyscale JPEG with DC coefficients only (block means),
    standard DC luminance Huffman table, a one-symbol (EOB) AC table."""
    px = texels(w, h)

    def seg(marker, payload):
        return b"\xff" + bytes([marker]) + struct.pack(">H", len(payload) + 2) + payload

    dc_bits = [0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0]
    dc_vals = list(range(12))
    ac_bits = [1] + [0] * 15
    ac_vals = [0]
    codes, code, k = {}, 0, 0
    for length in range(1, 17):  # canonical Huffman codes (JPEG Annex C)
        for _ in range(dc_bits[length - 1]):
            codes[dc_vals[k]] = (code, length)
            code, k = code + 1, k + 1
        code <<= 1
    bits = []

    def put(value, n):
        bits.extend((value >> (n - 1 - i)) & 1 for i in range(n))

    prev = 0
    for by in range(0, h, 8):
        for bx in range(0, w, 8):
            total = sum(px[(by + y) * w + bx + x] for y in range(8) for x in range(8))
            dc = (total - 64 * 128 + 32) // 64  # F(0,0) / 8 with quantizer 8
            diff, prev = dc - prev, dc
            cat = abs(diff).bit_length()
            put(*codes[cat])
            if cat:
                put(diff if diff >= 0 else diff + (1 << cat) - 1, cat)
            put(0, 1)  # EOB
    bits.extend([1] * (-len(bits) % 8))
    scan = bytearray()
    for i in range(0, len(bits), 8):
        byte = int("".join(map(str, bits[i:i + 8])), 2)
        scan.append(byte)
        if byte == 0xFF:
            scan.append(0)
    out = b"\xff\xd8"
    out += seg(0xDB, b"\x00" + bytes([8] * 64))
    out += seg(0xC0, struct.pack(">BHHB", 8, h, w, 1) + b"\x01\x11\x00")
    out += seg(0xC4, b"\x00" + bytes(dc_bits) + bytes(dc_vals))
    out += seg(0xC4, b"\x10" + bytes(ac_bits) + bytes(ac_vals))
    out += seg(0xDA, b"\x01\x01\x00\x00\x3f\x00")
    return out + bytes(scan) + b"\xff\xd9", len(out)


def jpeg_huge_header():
    """SOF0 claims 65500x65500 (4.3e9 texels), then a few scan bytes, no EOI."""
    good, scan_start = jpeg_grey()
    sof = good.index(b"\xff\xc0")
    patched = good[:sof + 5] + struct.pack(">HH", 65500, 65500) + good[sof + 9:]
    return patched[:scan_start + 4]


def bmp_rgb(w=W, h=H, claim=None):
    """24-bit BI_RGB BMP (bottom-up), or a header claiming `claim` = (w, h)."""
    cw, ch = claim or (w, h)
    v = texels(w, h)
    rows = b"".join(bytes(c for x in range(w) for c in (v[y * w + x],) * 3) + b"\0" * (-3 * w % 4)
                    for y in reversed(range(h)))
    info = struct.pack("<IiiHHIIiiII", 40, cw, ch, 1, 24, 0, len(rows), 2835, 2835, 0, 0)
    head = b"BM" + struct.pack("<IHHI", 14 + 40 + len(rows), 0, 0, 54)
    return head + info + rows


def dds_dxt1_truncated():
    """DDS header for a 256x256 DXT1 texture (32768 bytes of blocks), 64 given."""
    pf = struct.pack("<II4sIIIII", 32, 0x4, b"DXT1", 0, 0, 0, 0, 0)
    hdr = struct.pack("<IIIIIII", 124, 0x1007 | 0x80000, 256, 256, 32768, 0, 0) + b"\0" * 44 + pf
    hdr += struct.pack("<IIIII", 0x1000, 0, 0, 0, 0)
    return b"DDS " + hdr + lcg_bytes(64, 99)


def tga_header(kind, w, h, bpp=8, cmap=(0, 0, 0), desc=0x20):
    cmap_type = 1 if cmap[1] else 0
    return struct.pack("<BBBHHBHHHHBB", 0, cmap_type, kind, cmap[0], cmap[1], cmap[2], 0, 0, w, h, bpp, desc)


def tga_colormap_out_of_range(w=16, h=16):
    """Colour-mapped TGA (type 1) with a 4-entry 24-bit map whose pixel
    indices go up to 255."""
    return tga_header(1, w, h, 8, (0, 4, 24)) + bytes(range(12)) + texels(w, h)


def tga_colormap_valid(rle=False, w=16, h=16):
    """Colour-mapped TGA, 4-entry 24-bit map, every index in range; type 9
    (RLE) alternates run and raw packets."""
    idx = bytes((x * 7 + y * 3) % 4 for y in range(h) for x in range(w))
    if not rle:
        return tga_header(1, w, h, 8, (0, 4, 24)) + bytes(range(12)) + idx
    body = b""
    for i in range(0, len(idx), 8):
        if (i // 8) % 2:
            body += bytes([0x80 | 7, idx[i]])  # a run of 8
        else:
            body += bytes([7]) + idx[i:i + 8]  # 8 raw indices
    return tga_header(9, w, h, 8, (0, 4, 24)) + bytes(range(12)) + body


def manifest_binary():
    return lcg_bytes(1024, 4242)


# --- corpus ----------------------------------------------------------------


def corpus():
    files = {}
    files["empty.png"] = b""
    files["text.png"] = b"This is a plain text file, not a PNG image.\n"
    good_png = png_grey()
    files["truncated.png"] = good_png[: len(good_png) // 2]
    files["bitflip_crc.png"] = png_bitflip_crc()
    files["bitflip_idat.png"] = png_bitflip_idat()
    files["bitflip_zlib.png"] = png_bitflip_zlib()
    files["zero_width.png"] = png_header_only(0, 32)
    files["huge_header.png"] = png_header_only(100000, 100000)
    files["signature_only.png"] = PNG_SIG
    tga = tga_grey()
    files["truncated.tga"] = tga[: len(tga) // 2]
    tga_rle = tga_rle_grey()
    files["truncated_rle.tga"] = tga_rle[: len(tga_rle) // 2]
    tif, strip = tiff_grey(1)
    files["truncated.tif"] = tif[: strip + (len(tif) - strip) // 2]
    # A flip in the middle of a deflate stream often decodes to the full size
    # and only fails the trailing Adler-32, which libtiff never checks; so flip
    # one BTYPE bit of the first deflate block header instead, so the block
    # type becomes the reserved 11: an error before any byte is produced.
    ztif, zstrip = tiff_grey(8)
    btype = (ztif[zstrip + 2] >> 1) & 3  # after the 2-byte zlib header
    assert btype in (1, 2), "expected a Huffman-coded deflate block"
    files["bitflip.tif"] = flip(ztif, [zstrip + 2], mask=0x04 if btype == 1 else 0x02)
    exr, data_start = exr_float_y(0)
    files["truncated.exr"] = exr[: data_start + (len(exr) - data_start) // 2]
    zexr, zdata_start = exr_float_y(3)
    (zsize,) = struct.unpack("<i", zexr[zdata_start + 4:zdata_start + 8])
    assert zsize < 16 * 16 * 4, "the EXR chunk must be zlib data, not stored raw"
    zmid = zdata_start + 8 + (len(zexr) - zdata_start - 8) // 2  # inside the zlib stream
    files["bitflip.exr"] = flip(zexr, [zmid, zmid + 5, zmid + 17])
    files.update(hostile())
    return files


def hostile():
    """The hostile-input additions (issue 7); README.md lists each."""
    files = {}
    # PNG: claims and illegal layouts
    files["bomb_header.png"] = png_bomb_header()
    files["idat_split_by_text.png"] = png_idat_split_by_text()
    files["text_before_ihdr.png"] = png_text_before_ihdr()
    files["missing_plte.png"] = png_missing_plte()
    files["bad_bit_depth.png"] = png_bad_bit_depth()
    files["bad_filter.png"] = png_bad_filter()
    files["huge_chunk.png"] = png_huge_chunk()
    # TIFF: channel counts and sizes no real file has
    files["huge_channels.tif"] = tiff_file(tiff_entries(4, 4, spp=(4, 1 << 31)), texels(4, 4))
    files["many_channels.tif"] = tiff_file(tiff_entries(4, 4, spp=(3, 65535)), texels(4, 4))
    files["huge_header.tif"] = tiff_file(tiff_entries(100000, 100000), texels(4, 4))
    files["huge_dims.tif"] = tiff_file(tiff_entries(0xFFFFFFFF, 0xFFFFFFFF), texels(4, 4))
    files["bad_ifd_offset.tif"] = tiff_file(tiff_entries(4, 4), texels(4, 4), ifd_offset=0x7FFFFFF0)
    files["strip_offset_oob.tif"] = tiff_file(tiff_entries(4, 4, strip=0x7FFFFFF0), texels(4, 4))
    # OpenEXR: absurd headers
    files["huge_channels.exr"] = exr_huge_chlist()
    files["many_channels.exr"] = exr_many_channels()
    files["huge_window.exr"] = exr_huge_window()
    files["inverted_window.exr"] = exr_inverted_window()
    files["bad_compression.exr"] = exr_bad_compression()
    files["huge_chunk.exr"] = exr_huge_chunk()
    # JPEG, BMP, DDS, TGA
    jpg, scan_start = jpeg_grey()
    files["truncated.jpg"] = jpg[:scan_start + (len(jpg) - scan_start) // 2]
    files["huge_header.jpg"] = jpeg_huge_header()
    bmp = bmp_rgb()
    files["truncated.bmp"] = bmp[:len(bmp) // 2]
    files["huge_header.bmp"] = bmp_rgb(4, 4, claim=(100000, 100000))
    files["truncated.dds"] = dds_dxt1_truncated()
    files["huge_header.tga"] = tga_header(3, 65535, 65535) + texels(16, 16)
    files["colormap_out_of_range.tga"] = tga_colormap_out_of_range()
    # Polar maps with tampered metadata (valid as images: only polar --inverse,
    # shade and bench must refuse them)
    keys = polar_keys()
    files["polarmeta_bits.png"] = png_polar(polar_keys(bits="13"))
    files["polarmeta_bits_mismatch.png"] = png_polar(polar_keys(bits="8", table_size="512"))
    files["polarmeta_table_size.png"] = png_polar(polar_keys(table_size="4096"))
    files["polarmeta_table_size_huge.png"] = png_polar(polar_keys(table_size="9" * 40))
    files["polarmeta_missing_b_range.png"] = png_polar(without(keys, "bumpkit:polar:b_range"))
    files["polarmeta_empty_bits.png"] = png_polar(polar_keys(bits=""))
    files["polarmeta_version.png"] = png_polar(polar_keys(version="2"))
    files["polarmeta_frame.png"] = png_polar(polar_keys(frame="z-up"))
    files["polarmeta_long_value.png"] = png_polar(polar_keys(bits="1" * 3000))
    codes = polar_codes(8, 8, 512, 40, 778)
    codes[19], codes[40] = 1024, 65535  # 10-bit codes are 0..1023
    files["polarmeta_codes.png"] = png_polar(polar_keys(bits="10", table_size="2048"), codes)
    files["polarmeta_3ch.png"] = png_polar(keys, channels=3)
    files["polarmeta_nan.exr"] = exr_polar_float(nan=True)
    # Valid, if unusual: must be accepted (from-height exit 0)
    files["valid_palette.png"] = png_palette()
    files["valid_colormap.tga"] = tga_colormap_valid()
    files["valid_colormap_rle.tga"] = tga_colormap_valid(rle=True)
    files["valid_grey_alpha.png"] = png_grey_alpha()
    files["valid_odd_chunks16.png"] = png_odd_chunks16()
    files["valid_adam7_16.png"] = png_adam7_16()
    files["valid_ztxt_bomb.png"] = png_ztxt_bomb()
    files["valid_1x1.png"] = png_simple(1, 1, 8, 0, b"\x80", 1)
    files["valid_1x32.png"] = png_simple(1, 32, 16, 0, grey16(1, 32), 2)
    files["valid_32x1.png"] = png_simple(32, 1, 8, 0, texels(32, 1), 1)
    files["valid_polar16.png"] = png_polar(keys)
    files["valid_polar_float.exr"] = exr_polar_float()
    # Batch manifests with absurd contents (the 100 KB line and the entry with
    # 10000 options are made by the test at run time: they exceed 4 KB)
    files["manifest_binary.txt"] = manifest_binary()
    files["manifest_quote.txt"] = b'"valid_1x1.png out_1x1.png --strength 0.1\n'
    files["manifest_stage.txt"] = b"valid_1x1.png out_1x1.png @no-such-stage --strength 0.1\n"
    files["manifest_options.txt"] = (b"# absurd option values\n"
                                     b"valid_1x1.png out_a.png --strength 1e308\n")
    files["manifest_nul.txt"] = b"valid_1x1.png out\0_1x1.png\n"
    return files


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(here, "..", "testdata", "bad"))
    ap.add_argument("--good", action="store_true",
                    help="also write the uncorrupted bases (good_*), for checking this script")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    files = corpus()
    if args.good:
        files["good.png"] = png_grey()
        files["good.tga"] = tga_grey()
        files["good_rle.tga"] = tga_rle_grey()
        files["good.tif"] = tiff_grey(1)[0]
        files["good_zip.tif"] = tiff_grey(8)[0]
        files["good.exr"] = exr_float_y(0)[0]
        files["good_zip.exr"] = exr_float_y(3)[0]
        files["good.jpg"] = jpeg_grey()[0]
        files["good.bmp"] = bmp_rgb()
        files["good_plain.exr"] = exr_file(["Y"], 16, 16, values=lambda c, x, y: f32_bits(x / 16.0))
    for name, data in sorted(files.items()):
        with open(os.path.join(args.out, name), "wb") as f:
            f.write(data)
        print(f"{name:30} {len(data):6} bytes")


if __name__ == "__main__":
    main()
