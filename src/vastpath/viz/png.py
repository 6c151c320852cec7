"""PNG files of RGB pixels (the PNG specification, ISO/IEC 15948), compressed by zlib itself.

Every scanline is unfiltered (filter type 0) and the whole image is compressed at zlib level 1:
on the figures' flat colours this is both smaller and faster than Pillow's adaptive per-line
filters at the same level (the four figures of ``vastpath plan``: 0.97 against 1.08 MB, encoded
in 0.025 against 0.06 s), which choose a filter by trying all five on every line.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

PNG_COMPRESSION = 1
"""zlib level of the image data (the pixels are the same at every level)."""

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data and the CRC-32 of type and data."""
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(rgba: np.ndarray, dpi: float) -> bytes:
    """A PNG of the ``(height, width, 4)`` uint8 pixels ``rgba`` as 8-bit RGB (the alpha
    channel dropped), its resolution ``dpi`` in a pHYs chunk (rounded to whole pixels per
    metre, as Pillow writes it)."""
    from PIL import Image

    height, width = rgba.shape[:2]
    # Pillow's packer drops the alpha about 8x faster than a strided numpy copy
    pixels = np.ascontiguousarray(rgba)  # the buffer Pillow reads, row after row
    image = Image.frombuffer("RGBA", (width, height), pixels, "raw", "RGBA", 0, 1)
    rgb = image.tobytes("raw", "RGB")
    rows = np.empty((height, 1 + 3 * width), np.uint8)
    rows[:, 0] = 0  # filter type 0: None
    rows[:, 1:] = np.frombuffer(rgb, np.uint8).reshape(height, 3 * width)
    per_metre = int(dpi / 0.0254 + 0.5)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB, no interlace
    return b"".join((
        SIGNATURE,
        chunk(b"IHDR", header),
        chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),  # unit 1: the metre
        chunk(b"IDAT", zlib.compress(rows, PNG_COMPRESSION)),
        chunk(b"IEND", b""),
    ))  # fmt: skip
