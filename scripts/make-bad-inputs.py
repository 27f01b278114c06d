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
    for name, data in sorted(files.items()):
        with open(os.path.join(args.out, name), "wb") as f:
            f.write(data)
        print(f"{name:22} {len(data):6} bytes")


if __name__ == "__main__":
    main()
