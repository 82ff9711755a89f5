"""The FMU's serialized state as a tool that edits or migrates states sees
it: a header (magic, format, payload size, token hash, checksum) and the
payload, with the checksum (FNV-1a over the payload) recomputed after an
edit, so that the FMU's own validation, not the checksum, has to catch it."""

from __future__ import annotations

import struct

HEADER = struct.Struct("<IIQQQ")  # magic, format, payload size, GUID hash, checksum


def fnv1a(data: bytes) -> int:
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def forge(blob: bytes, payload: bytes) -> bytes:
    """The blob with a new payload and its checksum recomputed."""
    magic, fmt, _, guid, _ = HEADER.unpack_from(blob)
    return HEADER.pack(magic, fmt, len(payload), guid, fnv1a(payload)) + payload
