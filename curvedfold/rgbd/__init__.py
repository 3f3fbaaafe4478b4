"""Estimating a folded sheet's shape from RGBD images of a printed dot pattern (thesis chapter 5).

Stages, each a module of array functions (OpenCV comes from the ``rgbd`` extra and is
imported only where a stage needs it):

=============  ======================================================================
pattern        the 3 x 3-unique colour dot pattern over a crease pattern (5.1.3)
camera         pinhole cameras with distortion; the colour + depth rig (5.1.1)
render, synth  synthetic captures of folded models and checkerboards (the test bed)
calibrate      intrinsics, distortion, depth-to-colour extrinsics (5.1.2)
detect         dots per colour, 3 x 3 windows, outliers, growing (5.1.3)
cloud          registration, sheet coordinates, surface clouds, dots in 3D (5.1.4)
ruled          rulings and polygon model of one surface (5.1.4, Perriollat-Bartoli)
fit            a FoldModel's control values and pose fitted to a capture (10.2)
quality        per-stage quality figures, outlier dots, thresholds (docs/rgbd.md)
reconstruct    the stages above for one capture
=============  ======================================================================

Units: mm on the sheet and in 3D, pixels in images; cameras look along +z, x right,
y down. Files (PNG, camera TOML, PLY) are read and written by
:mod:`curvedfold.exchange.capture`.
"""

from .camera import Camera, Rig
from .detect import Blobs, Identified, detect_blobs, identify
from .fit import FitResult, fit_model
from .pattern import DotPattern
from .reconstruct import CaptureError, Reconstruction, reconstruct
from .synth import Capture, Settings, capture, checkerboards

__all__ = ["Blobs", "Camera", "Capture", "CaptureError", "DotPattern", "FitResult", "Identified", "Reconstruction",
           "Rig", "Settings", "capture", "checkerboards", "detect_blobs", "fit_model", "identify", "reconstruct"]
