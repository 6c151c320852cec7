"""png_bytes: a valid PNG (chunks, CRCs, unfiltered rows) that decodes to the given pixels."""

import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from vastpath.viz.png import SIGNATURE, png_bytes


def chunks(data: bytes) -> list[tuple[bytes, bytes]]:
    """The (type, data) chunks of a PNG, each CRC checked."""
    assert data[:8] == SIGNATURE
    found, at = [], 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length : at + 12 + length])
        assert crc == zlib.crc32(kind + body)
        found.append((kind, body))
        at += 12 + length
    return found


@pytest.mark.parametrize("shape", [(1, 1, 4), (7, 5, 4), (40, 64, 4)])
def test_pillow_decodes_the_pixels_as_rgb_without_the_alpha(shape):
    pixels = np.random.default_rng(3).integers(0, 256, shape, dtype=np.uint8)
    with Image.open(io.BytesIO(png_bytes(pixels, 110))) as image:
        assert image.mode == "RGB" and image.size == (shape[1], shape[0])
        assert image.info["dpi"] == pytest.approx((110, 110), abs=0.01)
        assert np.array_equal(np.asarray(image), pixels[..., :3])


def test_pixels_of_any_memory_layout():
    pixels = np.random.default_rng(5).integers(0, 256, (6, 9, 4), dtype=np.uint8)[:, ::-2]
    with Image.open(io.BytesIO(png_bytes(pixels, 72))) as image:
        assert np.array_equal(np.asarray(image), pixels[..., :3])


def test_the_chunks_header_resolution_and_unfiltered_rows():
    pixels = np.random.default_rng(4).integers(0, 256, (3, 2, 4), dtype=np.uint8)
    found = chunks(png_bytes(pixels, 110))
    assert [kind for kind, _ in found] == [b"IHDR", b"pHYs", b"IDAT", b"IEND"]
    assert found[0][1] == struct.pack(">IIBBBBB", 2, 3, 8, 2, 0, 0, 0)  # 2 x 3, 8-bit RGB
    assert found[1][1] == struct.pack(">IIB", 4331, 4331, 1)  # 110 / 0.0254 = 4330.7 per metre
    rows = np.frombuffer(zlib.decompress(found[2][1]), np.uint8).reshape(3, 1 + 2 * 3)
    assert (rows[:, 0] == 0).all()  # filter type 0 on every row
    assert np.array_equal(rows[:, 1:].reshape(3, 2, 3), pixels[..., :3])
    assert found[3][1] == b""
