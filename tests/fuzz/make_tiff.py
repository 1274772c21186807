#!/usr/bin/python3
"""make_tiff.py KIND OUT: writes a small TIFF stack byte by byte (no library),
for the fuzz seed corpus and the reliability table. KIND:
  u8      3 pages 4x3 8-bit, ImageJ description (unit micron, spacing 4), one IFD per page
  u8c     2 pages 4x3 8-bit in ImageJ's contiguous layout (images=2, one IFD)
  u16be   2 pages 5x2 16-bit big-endian
  f32     2 pages 3x3 32-bit float (SampleFormat 3)
  rgb     1 page 4x3 RGB (refused: not a grey stack)
  lzw     1 page 4x3 8-bit flagged LZW-compressed (refused)
  huge    1 page header claiming 2000000 x 2000000 x 8-bit with a 12-byte strip
  hugeij  ImageJ contiguous header claiming 60000 x 60000 x 100000 slices
  big     ImageJ contiguous header for 3000 x 3000 x 1000 8-bit (9 GB); extend the
          file with `truncate -s 9000000200` to get a sparse, valid-looking stack
"""
import struct
import sys

def ifd_bytes(e, entries, next_off, base):
    # entries: list of (tag, type, count, value_bytes); values > 4 bytes go after the IFD
    n = len(entries)
    head = struct.pack(e + "H", n)
    extra = b""
    body = b""
    extra_off = base + 2 + 12 * n + 4
    for tag, typ, count, val in sorted(entries):
        if len(val) <= 4:
            body += struct.pack(e + "HHI", tag, typ, count) + val.ljust(4, b"\0")
        else:
            body += struct.pack(e + "HHII", tag, typ, count, extra_off + len(extra))
            extra += val
            if len(extra) % 2:
                extra += b"\0"
    return head + body + struct.pack(e + "I", next_off) + extra

def stack(kind):
    e = ">" if kind == "u16be" else "<"
    w, h, pages, bps, fmt, spp, comp, desc, contiguous = 4, 3, 3, 8, 1, 1, 1, None, False
    claim = None
    if kind == "u8":
        desc = "ImageJ=1.53t\nslices=3\nunit=micron\nspacing=4.0\nloop=false\n"
    elif kind == "u8c":
        pages, contiguous = 2, True
        desc = "ImageJ=1.53t\nimages=2\nslices=2\nunit=micron\nspacing=4.0\nloop=false\n"
    elif kind == "u16be":
        w, h, pages, bps = 5, 2, 2, 16
    elif kind == "f32":
        w, h, pages, bps, fmt = 3, 3, 2, 32, 3
    elif kind == "rgb":
        pages, spp = 1, 3
    elif kind == "lzw":
        pages, comp = 1, 5
    elif kind == "huge":
        pages, claim = 1, (2000000, 2000000)
    elif kind == "hugeij":
        pages, contiguous, claim = 1, True, (60000, 60000)
        desc = "ImageJ=1.53t\nimages=100000\nslices=100000\nunit=micron\nspacing=4.0\n"
    elif kind == "big":
        pages, contiguous, claim = 1, True, (3000, 3000)
        desc = "ImageJ=1.53t\nimages=1000\nslices=1000\nunit=micron\nspacing=4.0\n"
    else:
        raise SystemExit("unknown kind " + kind)
    bpp = bps // 8 * spp
    plane = w * h * bpp
    data_pages = []
    for p in range(pages):
        if fmt == 3:
            vals = [float(p * 10 + i) for i in range(w * h)]
            data_pages.append(struct.pack(e + "%df" % (w * h), *vals))
        elif bps == 16:
            data_pages.append(struct.pack(e + "%dH" % (w * h), *[(p * 1000 + i * 37) % 65536 for i in range(w * h)]))
        else:
            data_pages.append(bytes((p * 50 + i * 7) % 256 for i in range(plane)))
    out = bytearray(struct.pack(e + "2sHI", b"II" if e == "<" else b"MM", 42, 8))
    # pixel data first, right after the header, then the IFDs
    offsets = []
    for d in data_pages:
        offsets.append(len(out))
        out += d
    if len(out) % 2:
        out += b"\0"
    ifd_pages = 1 if contiguous else pages
    for p in range(ifd_pages):
        ww, hh = claim if claim else (w, h)
        entries = [
            (256, 4, 1, struct.pack(e + "I", ww)),
            (257, 4, 1, struct.pack(e + "I", hh)),
            (258, 3, spp, struct.pack(e + "%dH" % spp, *([bps] * spp))),
            (259, 3, 1, struct.pack(e + "H", comp)),
            (262, 3, 1, struct.pack(e + "H", 2 if spp == 3 else 1)),
            (273, 4, 1, struct.pack(e + "I", offsets[p])),
            (277, 3, 1, struct.pack(e + "H", spp)),
            (278, 4, 1, struct.pack(e + "I", hh)),
            (279, 4, 1, struct.pack(e + "I", len(data_pages[p]) if not claim else ww * hh * bpp % 2**32)),
            (282, 5, 1, struct.pack(e + "II", 1, 4)),  # 0.25 px/unit: 4 um pixels
            (283, 5, 1, struct.pack(e + "II", 1, 4)),
            (296, 3, 1, struct.pack(e + "H", 1)),
        ]
        if fmt == 3:
            entries.append((339, 3, 1, struct.pack(e + "H", 3)))
        if desc and p == 0:
            entries.append((270, 2, len(desc) + 1, desc.encode() + b"\0"))
        here = len(out)
        # the next IFD's offset is known only after this one's size: build twice
        tmp = ifd_bytes(e, entries, 0, here)
        nxt = here + len(tmp) + (len(tmp) % 2) if p + 1 < ifd_pages else 0
        block = ifd_bytes(e, entries, nxt, here)
        struct.pack_into(e + "I", out, 4 if p == 0 else prev_next, here)
        prev_next = here + 2 + 12 * len(entries)
        out += block
        if len(out) % 2:
            out += b"\0"
    return bytes(out)

if __name__ == "__main__":
    kind, path = sys.argv[1], sys.argv[2]
    with open(path, "wb") as f:
        f.write(stack(kind))
