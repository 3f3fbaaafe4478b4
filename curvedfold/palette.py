"""Colours of a printed sheet: the dot pattern's inks (thesis 5.1.3), the paper and the
creases, 8-bit RGB. Core data shared by the SVG exporter (a printable pattern) and
:mod:`curvedfold.rgbd` (rendering and detecting the dots), so that neither imports the other.
"""

from __future__ import annotations

import numpy as np

__all__ = ["COLOUR_NAMES", "PRINT_RGB", "PAPER_RGB", "CREASE_RGB"]

COLOUR_NAMES = ("red", "green", "blue")
#: printed colours, 8-bit RGB, and the paper's white
PRINT_RGB = np.array([[205, 35, 40], [35, 165, 70], [35, 70, 200]], dtype=float)
PAPER_RGB = np.array([238.0, 236.0, 230.0])
CREASE_RGB = np.array([90.0, 90.0, 90.0])
