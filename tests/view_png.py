"""Checks a screenshot of `msc-client view` (tests/test_view.sh): decodes the
PNG with zlib alone (8-bit RGB or RGBA, not interlaced) and prints its size,
how many pixels are coloured (channels at least 40 apart: not the page's
greys, not its grey text) and in how many distinct colours; exits 1 unless
at least MIN_SHARE percent of the pixels are coloured, in at least
MIN_COLOURS colours (a blank or uniform canvas has next to none).

usage: view_png.py SHOT.png [MIN_SHARE [MIN_COLOURS]]"""
import struct
import sys
import zlib


def decode(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("%s: not a PNG" % path)
    pos, idat, hdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype not in (2, 6) or interlace:
        sys.exit("%s: depth %d colour type %d interlace %d not handled" % (path, depth, ctype, interlace))
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * bpp
    prev = bytearray(stride)
    rows = []
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((a + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0:
            sys.exit("%s: bad filter %d in row %d" % (path, f, y))
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    path = sys.argv[1]
    min_share = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
    min_colours = int(sys.argv[3]) if len(sys.argv) > 3 else 300
    w, h, bpp, rows = decode(path)
    coloured, colours = 0, set()
    for line in rows:
        for x in range(0, len(line), bpp):
            r, g, b = line[x], line[x + 1], line[x + 2]
            if max(r, g, b) - min(r, g, b) >= 40:
                coloured += 1
                colours.add((r, g, b))
    share = 100.0 * coloured / (w * h)
    print("%dx%d, %.1f%% of the pixels coloured, in %d colours" % (w, h, share, len(colours)))
    if share < min_share or len(colours) < min_colours:
        sys.exit("%s looks blank: %.1f%% coloured (want %.1f), %d colours (want %d)"
                 % (path, share, min_share, len(colours), min_colours))


main()
