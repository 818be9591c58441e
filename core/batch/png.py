"""A small PNG writer (zlib, no dependencies): contact sheets and overviews are composed in
numpy, and Blender's Image.save writes them with no compression (3x larger files). zlib level 6:
level 9 is 7% smaller and takes 12x as long (1 s for a 960x480 sheet)."""
import struct
import zlib

import numpy as np

from ..atomic import write_atomic


def _chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data +
            struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def encode_png(rgb, level=6):
    """PNG bytes of an (H, W, 3) uint8 array, top row first; rows use the Sub filter."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, c = rgb.shape
    if c != 3:
        raise ValueError(f"expected (H, W, 3) pixels, got {rgb.shape}")
    sub = rgb.astype(np.int16)
    sub[:, 1:] -= rgb[:, :-1]                 # Sub filter: each pixel minus its left neighbour
    rows = np.concatenate([np.ones((h, 1), np.uint8),
                           (sub % 256).astype(np.uint8).reshape(h, w * 3)], axis=1)
    return (b"\x89PNG\r\n\x1a\n" +
            _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            _chunk(b"IDAT", zlib.compress(rows.tobytes(), level)) + _chunk(b"IEND", b""))


def write_png(path, rgb, level=6):
    data = encode_png(rgb, level)
    write_atomic(path, lambda f: f.write(data))


def to_bytes(pixels):
    """Float pixels in 0..1 (Blender's, RGB or RGBA) -> uint8 RGB."""
    return np.clip(np.rint(np.asarray(pixels)[..., :3] * 255.0), 0, 255).astype(np.uint8)
