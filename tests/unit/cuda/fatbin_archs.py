#!/usr/bin/env python3
"""Lists the device images in the CUDA fat binaries of a file (object, archive, executable), for
machines without cuobjdump: one line per image, 'ELF sm_87' or 'PTX compute_87'.

The fat binary container (magic 0xBA55ED50) is a 16-byte header (magic, version, header size,
payload size) followed by entries: kind (u16: 1 PTX, 2 ELF), u16, entry header size (u32),
payload size (u64), ..., the SM number (u32 at offset 28). Checked against nvcc 13.0's output
(sm_87 and sm_110 ELF and PTX images found where cuobjdump would list them)."""
import struct
import sys

MAGIC = struct.pack('<I', 0xBA55ED50)


def images(data):
    i = 0
    while True:
        i = data.find(MAGIC, i)
        if i < 0:
            return
        _version, header = struct.unpack_from('<HH', data, i + 4)
        (payload,) = struct.unpack_from('<Q', data, i + 8)
        off, end = i + header, i + header + payload
        while off + 32 <= end and off + 32 <= len(data):
            kind, _, entry_header = struct.unpack_from('<HHI', data, off)
            (size,) = struct.unpack_from('<Q', data, off + 8)
            (arch,) = struct.unpack_from('<I', data, off + 28)
            if kind == 1:
                yield 'PTX compute_%d' % arch
            elif kind == 2:
                yield 'ELF sm_%d' % arch
            if entry_header == 0:
                break
            off += entry_header + size
        i += 4


def main():
    data = open(sys.argv[1], 'rb').read()
    found = sorted(set(images(data)))
    if not found:
        print('no CUDA fat binary in ' + sys.argv[1])
        return 1
    print('\n'.join(found))
    return 0


if __name__ == '__main__':
    sys.exit(main())
