"""Several SVG pictures side by side in one SVG (e.g. the gap and the sphere metric of a
rotational design)."""

from __future__ import annotations

import re

__all__ = ["side_by_side"]


def side_by_side(pictures: list[bytes]) -> bytes:
    """One SVG with ``pictures`` (SVG documents with pixel ``width``/``height``) in a row."""
    parts, x, height = [], 0.0, 0.0
    for svg in pictures:
        text = svg.decode("utf-8")
        text = re.sub(r"^<\?xml[^>]*\?>\s*", "", text)
        w = float(re.search(r'width="([0-9.]+)px"', text).group(1))
        h = float(re.search(r'height="([0-9.]+)px"', text).group(1))
        text = re.sub(r"^<svg ", f'<svg x="{x:g}" y="0" ', text, count=1)
        parts.append(text)
        x += w
        height = max(height, h)
    return (f'<?xml version="1.0" encoding="utf-8" ?>\n<svg xmlns="http://www.w3.org/2000/svg" '
            f'xmlns:xlink="http://www.w3.org/1999/xlink" width="{x:g}px" height="{height:g}px" '
            f'viewBox="0 0 {x:g} {height:g}">' + "".join(parts) + "</svg>\n").encode("utf-8")
