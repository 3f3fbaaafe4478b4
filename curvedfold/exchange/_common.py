"""Helpers shared by the exporters and the file readers."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..contracts import Model, is_motion
from ..errors import ExportError, SpecError
from ..mesh import Mesh

__all__ = ["is_motion", "finite_mesh", "normalised_uv", "read_bytes", "model_name", "dumps_toml"]


def finite_mesh(model: Model | Mesh) -> Mesh:
    """The model's mesh (or the mesh itself), checked to hold no NaN or infinity."""
    mesh = model if isinstance(model, Mesh) else model.mesh()
    for values, name in ((mesh.vertices_2d, "vertices_2d"), (mesh.vertices_3d, "vertices_3d"),
                         (mesh.edge_fold_angle, "edge_fold_angle")):
        if not np.all(np.isfinite(values)):
            raise ExportError(f"the mesh has non-finite {name}; nothing written")
    return mesh


def normalised_uv(mesh, paper) -> np.ndarray:
    """The 2D pattern mapped to [0, 1]^2 by the paper's bounding box, (V, 2)."""
    xmin, ymin, xmax, ymax = paper.bounds
    return (mesh.vertices_2d - [xmin, ymin]) / [xmax - xmin, ymax - ymin]


def read_bytes(path: str | Path, what: str = "file", *, limit: int | None = None) -> bytes:
    """The bytes of an input file; a :class:`SpecError` naming the file (and ``what`` it
    is) when it cannot be read, or when it is larger than ``limit`` bytes (checked before
    the file is read)."""
    try:
        with open(path, "rb") as f:
            if limit is None:
                return f.read()
            size = os.fstat(f.fileno()).st_size
            data = b"" if size > limit else f.read(limit + 1)  # a pipe or device reports size 0
            if size > limit or len(data) > limit:
                raise SpecError(f"expected a {what} of at most {limit:_} bytes, got"
                                f" {max(size, len(data)):_}{'' if size > limit else ' or more'}",
                                source=str(path))
            return data
    except OSError as err:
        raise SpecError(f"cannot read the {what} ({err.strerror or err})", source=str(path)) from None


def model_name(model) -> str:
    """The design's name, "model" for a bare mesh."""
    return "model" if isinstance(model, Mesh) else model.name


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def dumps_toml(data: dict, prefix: str = "") -> str:
    """TOML text of a mapping of scalars, arrays, tables and arrays of tables."""
    lines, tables = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v, False))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables.append((k, v, True))
        else:
            lines.append(f"{_key(k)} = {_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v, array in tables:
        name = f"{prefix}{_key(k)}"
        for item in (v if array else [v]):
            out += f"\n[[{name}]]\n" if array else f"\n[{name}]\n"
            out += dumps_toml(item, prefix=name + ".")
    return out
