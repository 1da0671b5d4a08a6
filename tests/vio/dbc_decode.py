#!/usr/bin/python3
"""Independent decoder for the DBC cross-check (tests/vio/test_dbc.cpp).

Usage: dbc_decode.py DBC_FILE FRAMES_FILE

FRAMES_FILE has one frame per line: the 29-bit identifier and the payload in hex, e.g.
"0CAD1380 807DFDFFFFFFFFFF". Each frame is looked up by identifier in the DBC and decoded with
canmatrix (python3-canmatrix), which shares no code with hitch's C++ codec. Frames with a signal
named "Crc" also get their CRC-8/SAE-J1850 recomputed here (poly 0x1D, init 0xFF, xorout 0xFF,
over the identifier as 4 little-endian bytes and data bytes 0..6), again independently.

Prints one JSON document to stdout:
  {"frames": {NAME: {"id": ID, "signals": [NAME, ...]}, ...},
   "decoded": [{"line": N, "id": ID, "frame": NAME or null,
                "signals": {NAME: {"raw": INT, "phys": FLOAT, "named": STR or null}},
                "crc_ok": BOOL or null}, ...]}
("named" is the value table's name of the raw value, null without one.)
Exit status: 0 on success, 2 on bad usage or input, 3 when canmatrix cannot be imported.
"""

import json
import struct
import sys


def crc8_sae_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        import canmatrix.formats  # noqa: PLC0415 (import here to report a clear error)
    except ImportError as error:
        print(f"dbc_decode.py: cannot import canmatrix ({error}); install python3-canmatrix "
              "(deploy/install-deps.sh) and run with /usr/bin/python3", file=sys.stderr)
        return 3

    databases = canmatrix.formats.loadp(argv[1])
    if len(databases) != 1:
        print(f"dbc_decode.py: expected one database in {argv[1]}", file=sys.stderr)
        return 2
    db = next(iter(databases.values()))
    by_id = {}
    frames = {}
    for frame in db.frames:
        by_id[frame.arbitration_id.id] = frame
        frames[frame.name] = {"id": frame.arbitration_id.id,
                              "extended": bool(frame.arbitration_id.extended),
                              "signals": [s.name for s in frame.signals]}

    decoded = []
    with open(argv[2], encoding="ascii") as lines:
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            id_hex, data_hex = line.split()
            can_id = int(id_hex, 16)
            data = bytes.fromhex(data_hex)
            entry = {"line": number, "id": can_id, "frame": None, "signals": {}, "crc_ok": None}
            frame = by_id.get(can_id)
            if frame is not None:
                entry["frame"] = frame.name
                for name, value in frame.decode(data).items():
                    named = value.named_value
                    entry["signals"][name] = {"raw": int(value.raw_value),
                                              "phys": float(value.phys_value),
                                              "named": named if isinstance(named, str) else None}
                if "Crc" in entry["signals"]:
                    expected = crc8_sae_j1850(struct.pack("<I", can_id) + data[:7])
                    entry["crc_ok"] = expected == data[7]
            decoded.append(entry)

    json.dump({"frames": frames, "decoded": decoded}, sys.stdout, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
