#!/usr/bin/env python3
"""Writes the small binary seeds of the fuzz harnesses (tests/fuzz/seeds/<harness>/*.bin).

The layouts are the ones harness_input.cpp and harness_io.cpp document. Text harnesses take their seeds
from the repo's configs and fixtures at run time (scripts/hardening/fuzz.sh); these are the inputs no file
in the repo provides. Re-run after changing a harness's input layout: python3 tests/fuzz/seeds/make_seeds.py
"""

import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

SPACENAVIGATOR = bytes.fromhex(
    "05 01 09 08 a1 01 a1 00 85 01 16 a2 fe 26 5e 01 36 88 fa 46 78 05 55 0c 65 11 09 30 09 31 09 32 "
    "75 10 95 03 81 06 c0 a1 00 85 02 09 33 09 34 09 35 75 10 95 03 81 06 c0 a1 02 85 03 05 01 05 09 "
    "19 01 29 02 15 00 25 01 35 00 45 01 75 01 95 02 81 02 95 0e 81 03 c0 a1 02 85 04 05 08 09 4b 15 "
    "00 25 01 95 01 75 01 91 02 95 01 75 07 91 03 c0 c0")
BOOT_KEYBOARD = bytes.fromhex(
    "05 01 09 06 a1 01 05 07 19 e0 29 e7 15 00 25 01 75 01 95 08 81 02 95 01 75 08 81 01 95 05 75 01 "
    "05 08 19 01 29 05 91 02 95 01 75 03 91 01 95 06 75 08 15 00 25 65 05 07 19 00 29 65 81 00 c0")
KNOB_BOX = bytes.fromhex(
    "05 0c 09 01 a1 01 85 01 05 01 09 37 15 81 25 7f 75 08 95 01 81 06 "
    "05 09 19 01 29 02 15 00 25 01 75 01 95 02 81 02 75 06 95 01 81 03 "
    "85 02 05 01 09 36 15 00 26 ff 03 75 0a 95 01 81 02 75 06 95 01 81 03 "
    "05 0c 19 00 2a ff 03 15 00 26 ff 03 75 10 95 01 81 00 c0")
RADIAL = bytes.fromhex(
    "05 01 09 0e a1 01 85 01 05 0d 09 21 a1 00 05 09 09 01 95 01 75 01 15 00 25 01 81 02 "
    "05 01 09 37 95 01 75 0f 55 0f 65 14 36 f0 f1 46 10 0e 16 f0 f1 26 10 0e 81 06 c0 c0")
# Push/Pop, a long item and a 4-byte extended usage: the parser's rarer paths.
ODD_ITEMS = bytes.fromhex(
    "05 01 09 05 a1 01 a4 15 00 26 ff 00 75 08 95 02 0b 30 00 01 00 0b 31 00 01 00 81 02 b4 "
    "fe 02 01 aa bb 05 09 19 01 29 08 15 00 25 01 75 01 95 08 81 02 c0")


def write(harness, name, data):
    folder = os.path.join(HERE, harness)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def reports(*rs):
    return b"".join(bytes([len(r)]) + bytes(r) for r in rs)


def main():
    for name, d in [("spacenavigator", SPACENAVIGATOR), ("boot_keyboard", BOOT_KEYBOARD),
                    ("knob_box", KNOB_BOX), ("radial", RADIAL), ("odd_items", ODD_ITEMS)]:
        write("report_descriptor", name + ".bin", d)

    def generic(flags, desc, *rs):
        return bytes([flags]) + struct.pack("<H", len(desc)) + desc + reports(*rs)
    write("generic_hid", "knob_box.bin", generic(0, KNOB_BOX, [1, 3, 1], [1, 0xfd, 0], [2, 0xff, 0x03, 0x34, 0x12]))
    write("generic_hid", "keyboard.bin", generic(4, BOOT_KEYBOARD, [2, 0, 4, 5, 0, 0, 0, 0], [0] * 8))
    write("generic_hid", "radial.bin", generic(3, RADIAL, [1, 50, 0], [1, 0xed, 0xff]))
    write("generic_hid", "spacenavigator.bin",
          generic(8, SPACENAVIGATOR, [1, 10, 0, 0xf6, 0xff, 0, 0], [2, 0, 0, 0, 0, 0xaf, 0], [3, 1, 0]))

    write("spacemouse", "split.bin", reports([1, 10, 0, 0xf6, 0xff, 0, 0], [2, 0, 0, 0, 0, 0xaf, 0], [3, 1, 0],
                                             [3, 0, 0], [0x17, 80]))
    write("spacemouse", "combined.bin", reports([1] + [0x20, 0] * 6, [1] + [0] * 12, [3, 3, 0, 0, 0]))

    write("shuttle", "xpress.bin", bytes([0]) + reports([0, 0, 0, 0, 0], [3, 1, 0, 0x10, 0], [0xf9, 0xff, 0, 0, 0],
                                                        [0, 0, 0, 0, 0]))
    write("shuttle", "pro.bin", bytes([2]) + reports([7, 5, 0, 0xff, 0x7f], [0, 4, 0, 0, 0]))

    ev = lambda t, c, v, dt: struct.pack("<HHiH", t, c, v, dt)
    write("evdev", "powermate.bin", bytes([0]) + ev(2, 7, 1, 1000) + ev(0, 0, 0, 0) + ev(1, 0x100, 1, 500) +
          ev(0, 0, 0, 0) + ev(1, 0x100, 0, 500) + ev(0, 0, 0, 0))
    write("evdev", "abs.bin", bytes([1]) + struct.pack("<Hii", 0, -100, 100) + ev(3, 0, 50, 1000) + ev(0, 0, 0, 0) +
          ev(0, 0, 3, 0) + ev(3, 0, -100, 10) + ev(0, 0, 0, 0))

    edge = lambda line, level, dt: struct.pack("<bbH", line, level, dt)
    cw = [(1, 0), (0, 0), (1, 1), (0, 1)]
    write("gpio", "encoder.bin", bytes([1 | (2 << 1) | (3 << 3), 0, 1, 1]) +
          b"".join(edge(l, v, 2000) for l, v in cw * 2))
    write("gpio", "button.bin", bytes([0x40, 5, 1, 1]) + edge(0, 0, 1000) + edge(0, 1, 500) + edge(0, 0, 300) +
          edge(0, 1, 30000))

    # NIfTI-1: a valid 4x3x2 uint8 volume with qform and sform, and a gzip-harness variant (cut byte first).
    hdr = bytearray(348)
    struct.pack_into("<i", hdr, 0, 348)
    struct.pack_into("<8h", hdr, 40, 3, 4, 3, 2, 1, 1, 1, 1)
    struct.pack_into("<hh", hdr, 70, 2, 8)  # datatype uint8, bitpix
    struct.pack_into("<8f", hdr, 76, 1, 0.5, 0.5, 2.0, 1, 1, 1, 1)
    struct.pack_into("<f", hdr, 108, 352.0)  # vox_offset
    struct.pack_into("<ff", hdr, 112, 2.0, -10.0)  # scl_slope, scl_inter
    struct.pack_into("<hh", hdr, 252, 1, 1)  # qform_code, sform_code
    struct.pack_into("<3f", hdr, 256, 0.0, 0.0, 0.0)  # quatern b c d
    struct.pack_into("<3f", hdr, 268, -1.0, -1.0, -2.0)  # qoffset
    struct.pack_into("<12f", hdr, 280, 0.5, 0, 0, -1, 0, 0.5, 0, -1, 0, 0, 2.0, -2)
    hdr[344:348] = b"n+1\0"
    volume = bytes(hdr) + b"\0" * 4 + bytes(range(24))
    write("nifti", "tiny_uint8.nii", volume)
    float_hdr = bytearray(hdr)
    struct.pack_into("<hh", float_hdr, 70, 16, 32)  # float32
    struct.pack_into("<h", float_hdr, 252, 0)      # no qform
    nan = struct.pack("<f", float("nan"))
    write("nifti", "tiny_float_nan.nii", bytes(float_hdr) + b"\0" * 4 + struct.pack("<23f", *range(23)) + nan)
    write("nifti_gz", "tiny_uint8.bin", b"\0" + volume)
    write("nifti_gz", "tiny_uint8_cut.bin", b"\xf8" + volume)



if __name__ == "__main__":
    main()
