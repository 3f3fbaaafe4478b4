"""PNG pictures of models (:mod:`curvedfold.picture`): one image, or an animated PNG.

Encoded with pillow (a dependency of the package: it also draws the pictures' text
and writes animated PNGs, which a small zlib encoder would have to grow into).
"""

from __future__ import annotations

import io

import numpy as np

from ._common import is_motion

__all__ = ["encode", "encode_animation", "to_bytes"]


def encode(image: np.ndarray) -> bytes:
    """PNG bytes of an RGB ``(H, W, 3)`` or grey ``(H, W)`` uint8 image."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def encode_animation(images, *, duration_ms: int = 120, loop: int = 0) -> bytes:
    """An animated PNG (APNG) of equally sized RGB images, ``duration_ms`` a frame, looping."""
    from PIL import Image

    pics = [Image.fromarray(np.ascontiguousarray(a, dtype=np.uint8)) for a in images]
    buf = io.BytesIO()
    pics[0].save(buf, format="PNG", save_all=True, append_images=pics[1:], duration=duration_ms,
                 loop=loop, disposal=0, blend=0)
    return buf.getvalue()


def to_bytes(model) -> bytes:
    """The default picture: a model from the iso view beside its crease pattern, a motion
    as a filmstrip."""
    from ..picture import filmstrip, render

    if is_motion(model):
        return encode(filmstrip(model))
    return encode(render(model, pattern=True))
