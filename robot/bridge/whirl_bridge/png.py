"""A small PNG writer (zlib, no filter) for when OpenCV is not installed: 8-bit RGB colour and
16-bit greyscale depth, as the link carries them."""

from __future__ import annotations

import struct
import zlib

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_RGB, _GREY = 2, 0


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _encode(width: int, height: int, bit_depth: int, colour_type: int, pixels: bytes, bytes_per_pixel: int) -> bytes:
    stride = width * bytes_per_pixel
    if width <= 0 or height <= 0 or len(pixels) != stride * height:
        raise ValueError("PNG: %d bytes of pixels for %d x %d x %d bytes"
                         % (len(pixels), width, height, bytes_per_pixel))
    # Each row starts with its filter type, 0 (none).
    raw = b"".join(b"\x00" + pixels[r * stride:(r + 1) * stride] for r in range(height))
    header = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return _SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(raw, 1)) + _chunk(b"IEND", b"")


def encode_rgb8(width: int, height: int, rgb: bytes) -> bytes:
    """Colour: rows of R, G, B bytes."""
    return _encode(width, height, 8, _RGB, rgb, 3)


def encode_grey16(width: int, height: int, big_endian_u16: bytes) -> bytes:
    """Depth: rows of big-endian 16-bit values (PNG's byte order), e.g. millimetres."""
    return _encode(width, height, 16, _GREY, big_endian_u16, 2)
