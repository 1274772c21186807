#!/usr/bin/python3
"""tiff_complete.py FILE: exit 0 if every strip of every page of the TIFF lies
inside the file (a stack cut short by a kill fails this), 1 otherwise."""
import struct
import sys

def main(path):
    b = open(path, "rb").read()
    if len(b) < 8 or b[:2] not in (b"II", b"MM"):
        return 1
    e = "<" if b[:2] == b"II" else ">"
    off = struct.unpack_from(e + "I", b, 4)[0]
    sizes = {1: 1, 2: 1, 3: 2, 4: 4, 5: 8, 16: 8}
    pages = 0
    while off:
        if off + 2 > len(b):
            return 1
        n = struct.unpack_from(e + "H", b, off)[0]
        if off + 2 + 12 * n + 4 > len(b):
            return 1
        tags = {}
        for i in range(n):
            tag, typ, cnt = struct.unpack_from(e + "HHI", b, off + 2 + 12 * i)
            size = sizes.get(typ, 1) * cnt
            vo = off + 2 + 12 * i + 8 if size <= 4 else struct.unpack_from(e + "I", b, off + 2 + 12 * i + 8)[0]
            if typ in (3, 4) and vo + size <= len(b):
                fmt = "H" if typ == 3 else "I"
                tags[tag] = struct.unpack_from(e + "%d%s" % (cnt, fmt), b, vo)
        for o, c in zip(tags.get(273, ()), tags.get(279, ())):
            if o + c > len(b):
                return 1
        pages += 1
        off = struct.unpack_from(e + "I", b, off + 2 + 12 * n)[0]
    return 0 if pages else 1

if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
