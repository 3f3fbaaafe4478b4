"""Designs in every mode, shared by the tests (tests/ is on pytest's pythonpath)."""

from __future__ import annotations

import numpy as np
import curvedfold as cf

# Three designs per mode (control values; degrees for angles). Each carries torsion or a
# varying folding angle so that no figure vanishes identically.
DESIGNS = {
    "2d": [
        dict(k2d=[0.00625, 0.00714, 0.00667, 0.00625], alpha_deg=[30, 32, 34, 36], tau=[0, 0.001, 0, -0.001]),
        dict(k2d=[0.007, 0.006], alpha_deg=[40, 36, 32], tau=[0.001, 0.0005, 0, -0.0005]),
        dict(k2d=[0.0055, 0.0065, 0.006, 0.0058, 0.0062], alpha_deg=[35, 30, 30, 35], tau=[0, -0.001, 0, 0.001]),
    ],
    "3d": [
        dict(k=[0.0075, 0.0082, 0.0080, 0.0074], tau=[0.0005, 0.0008, -0.0002, -0.0008], alpha_deg=[34, 32, 33, 35]),
        dict(k=[0.008, 0.0075], tau=[0.0, 0.0006, 0.0], alpha_deg=[30, 34]),
        dict(k=[0.0068, 0.0072, 0.0078], tau=[-0.0004, 0.0004], alpha_deg=[28, 31, 29, 33]),
    ],
    "curves": [
        dict(k2d=[0.00625, 0.00714, 0.00667, 0.00625], k=[0.00722, 0.00842, 0.00805, 0.00773], tau=[0, 0.0008, 0, -0.0008]),
        dict(k2d=[0.006, 0.0065], k=[0.0072, 0.0076, 0.0079], tau=[0.0005, -0.0005]),
        dict(k2d=[0.0066, 0.0062, 0.0064], k=[0.0080, 0.0074, 0.0081], tau=[0.0, 0.0004, 0.0, -0.0004]),
    ],
    "rulings": [
        dict(k2d=[0.00625, 0.00714, 0.00667, 0.00625], beta_left_deg=[96, 93, 88, 84], beta_right_deg=[82, 86, 91, 95], alpha_deg=33),
        dict(k2d=[0.0065, 0.006], beta_left_deg=[92, 88], beta_right_deg=[86, 90, 94], alpha_deg=30),
        dict(k2d=[0.006, 0.0068, 0.0062], beta_left_deg=[85, 90, 95], beta_right_deg=[88, 92, 90, 87], alpha_deg=36),
    ],
}
PLACEMENT = dict(length=260.0, start=(-14.0, 17.0), heading=np.radians(50.0))


def make_crease(mode: str, design: dict, samples: int, **extra) -> cf.Crease:
    """A crease of ``mode`` from a DESIGNS entry (angles in degrees)."""
    d = dict(design)
    place = {**PLACEMENT, **extra}
    rad = np.radians
    if mode == "2d":
        return cf.Crease.from_2d(k2d=d["k2d"], alpha=rad(d["alpha_deg"]), tau=d["tau"], samples=samples, **place)
    if mode == "3d":
        return cf.Crease.from_3d(k=d["k"], tau=d["tau"], alpha=rad(d["alpha_deg"]), samples=samples, **place)
    if mode == "curves":
        return cf.Crease.from_curves(k2d=d["k2d"], k=d["k"], tau=d["tau"], samples=samples, **place)
    return cf.Crease.from_ruling_angles(k2d=d["k2d"], beta_left=rad(d["beta_left_deg"]),
                                        beta_right=rad(d["beta_right_deg"]),
                                        alpha_mid=rad(d["alpha_deg"]), samples=samples, **place)


def one_crease_toml(name: str, samples: int, *, height: float = 200.0,
                    assignment: str | None = "valley") -> str:
    """The spec text of the bundled one-crease design (``DESIGNS["2d"][0]`` at ``PLACEMENT``)
    on a 200 mm wide sheet, small enough for a test; ``assignment=None`` leaves the default."""
    d = DESIGNS["2d"][0]
    text = (f'version = 1\nname = "{name}"\n[paper]\nwidth = 200.0\nheight = {height!r}\n'
            f'[[crease]]\nmode = "2d"\nsamples = {samples}\nlength = {PLACEMENT["length"]!r}\n'
            f'start = {list(PLACEMENT["start"])!r}\nheading_deg = 50.0\n'
            f'k2d = {d["k2d"]!r}\nalpha_deg = {[float(a) for a in d["alpha_deg"]]!r}\n'
            f'tau = {[float(t) for t in d["tau"]]!r}\n')
    return text + (f'assignment = "{assignment}"\n' if assignment else "")
