"""Calibration of the colour camera, the depth camera and the rig (thesis 5.1.2).

Both cameras see the same checkerboards: the colour camera in its image, the depth
camera in its amplitude (infrared) image. Inner corners come from OpenCV's detector
with sub-pixel refinement, or from a file when given by hand (the thesis had to:
OpenCV's detector failed on its blurred images). Each camera's intrinsics and
distortion follow from ``cv2.calibrateCamera``; the depth-to-colour rotation and
translation from ``cv2.stereoCalibrate`` with both intrinsics fixed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CurvedFoldError
from .camera import Camera, Rig

__all__ = ["CalibrationError", "RigCalibration", "board_points", "calibrate_camera", "calibrate_rig",
           "find_corners"]


class CalibrationError(CurvedFoldError, ValueError):
    """Too few usable checkerboard views, or corners that do not fit a board."""


def board_points(board=(9, 6), square_mm: float = 20.0) -> np.ndarray:
    """Inner corners ``(cols * rows, 3)`` of a board in its own plane (z = 0), OpenCV's order."""
    cols, rows = board
    j, i = np.mgrid[0:rows, 0:cols]
    return np.c_[i.ravel() * square_mm, j.ravel() * square_mm, np.zeros(i.size)]


def find_corners(image: np.ndarray, board=(9, 6)) -> np.ndarray | None:
    """Inner corners ``(cols * rows, 2)`` of a checkerboard in an image, or None."""
    import cv2

    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    ok, corners = cv2.findChessboardCorners(
        grey, tuple(board), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not ok:
        return None
    win = max(2, min(11, int(min(grey.shape) / 60)))
    corners = cv2.cornerSubPix(grey, corners, (win, win), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-4))
    return corners.reshape(-1, 2).astype(float)


def calibrate_camera(corners: list[np.ndarray], size: tuple[int, int], *, board=(9, 6),
                     square_mm: float = 20.0, fix_k3: bool = True) -> tuple[Camera, float]:
    """A camera from corners of several views; and the RMS reprojection error (pixels).

    ``fix_k3`` keeps the sixth-order radial term at zero (OpenCV's advice for lenses
    that are not wide-angle: with few views it otherwise trades off against the focal
    length)."""
    import cv2

    if len(corners) < 3:
        raise CalibrationError(f"expected corners in at least 3 views, got {len(corners)}")
    obj = [board_points(board, square_mm).astype(np.float32)] * len(corners)
    img = [c.reshape(-1, 1, 2).astype(np.float32) for c in corners]
    flags = cv2.CALIB_FIX_K3 if fix_k3 else 0
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, tuple(size), None, None, flags=flags)
    d = np.zeros(5)
    d[:min(5, dist.size)] = dist.ravel()[:5]
    return Camera(int(size[0]), int(size[1]), K[0, 0], K[1, 1], K[0, 2], K[1, 2], d), float(rms)


@dataclass(frozen=True)
class RigCalibration:
    """A calibrated rig with its RMS reprojection errors (pixels) and the views used."""

    rig: Rig
    colour_rms: float
    depth_rms: float
    stereo_rms: float
    views: int

    def to_dict(self) -> dict:
        return {"colour_rms_px": self.colour_rms, "depth_rms_px": self.depth_rms,
                "stereo_rms_px": self.stereo_rms, "views": self.views}


def calibrate_rig(colour: list[np.ndarray | None], depth: list[np.ndarray | None], *,
                  colour_size: tuple[int, int], depth_size: tuple[int, int], board=(9, 6),
                  square_mm: float = 20.0, fix_k3: bool = True) -> RigCalibration:
    """Both cameras and ``X_colour = R X_depth + t`` from corners of the same views
    (None where a view's corners were not found in that camera)."""
    import cv2

    if len(colour) != len(depth):
        raise CalibrationError(f"expected as many colour as depth views, got {len(colour)} and {len(depth)}")
    col_cam, col_rms = calibrate_camera([c for c in colour if c is not None], colour_size,
                                        board=board, square_mm=square_mm, fix_k3=fix_k3)
    dep_cam, dep_rms = calibrate_camera([d for d in depth if d is not None], depth_size,
                                        board=board, square_mm=square_mm, fix_k3=fix_k3)
    both = [(c, d) for c, d in zip(colour, depth) if c is not None and d is not None]
    if len(both) < 3:
        raise CalibrationError(f"expected at least 3 views seen by both cameras, got {len(both)}")
    obj = [board_points(board, square_mm).astype(np.float32)] * len(both)
    rms, _, _, _, _, R, T, _, _ = cv2.stereoCalibrate(
        obj, [d.reshape(-1, 1, 2).astype(np.float32) for _, d in both],
        [c.reshape(-1, 1, 2).astype(np.float32) for c, _ in both],
        dep_cam.K, dep_cam.distortion.copy(), col_cam.K, col_cam.distortion.copy(), tuple(depth_size),
        flags=cv2.CALIB_FIX_INTRINSIC,
        criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-10))
    return RigCalibration(Rig(col_cam, dep_cam, R, T.ravel()), col_rms, dep_rms, float(rms), len(both))
