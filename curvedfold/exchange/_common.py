"""Helpers shared by the exporters."""

from __future__ import annotations

import numpy as np

from ..errors import ExportError


def is_motion(obj) -> bool:
    """A FoldMotion (its frames go to one animated or multi-frame file)."""
    return hasattr(obj, "meshes") and hasattr(obj, "frames")


def finite_mesh(model):
    """The model's mesh, checked to hold no NaN or infinity."""
    mesh = model.mesh() if hasattr(model, "mesh") else model
    for name in ("vertices_2d", "vertices_3d", "edge_fold_angle"):
        if not np.all(np.isfinite(getattr(mesh, name))):
            raise ExportError(f"the mesh has non-finite {name}; nothing written")
    return mesh


def normalised_uv(mesh, paper) -> np.ndarray:
    """The 2D pattern mapped to [0, 1]^2 by the paper's bounding box, (V, 2)."""
    xmin, ymin, xmax, ymax = paper.bounds
    return (mesh.vertices_2d - [xmin, ymin]) / [xmax - xmin, ymax - ymin]


def model_name(model) -> str:
    return getattr(model, "name", "model")
