"""glTF 2.0 binary (.glb): triangulated, flat normals, TEXCOORD_0 = the 2D pattern.

Each face's vertices are written once per face so that the normals stay
flat across the crease and the rulings. TEXCOORD_0 is the crease pattern
normalised to the paper's bounding box with v flipped, ``(u, 1 - v)``,
because glTF puts the texture origin at the top-left; ``asset.extras.curvedfold``
gives the box, so the pattern in mm can be read back (and each frame of a
morphing animation carries its own pattern as TEXCOORD_0 deltas: the rulings
move). Units are metres in
glTF; positions are written in metres (mm / 1000) as the specification asks.
The material is double-sided (a sheet has two faces).
"""

from __future__ import annotations

import json
import struct

import numpy as np

from ._common import finite_mesh, is_motion, model_name, normalised_uv

_FLOAT, _UINT = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
MM = 1e-3


def _pad(data: bytes, fill: bytes) -> bytes:
    return data + fill * (-len(data) % 4)


class _Builder:
    """Collects buffer views and accessors into one binary buffer."""

    def __init__(self) -> None:
        self.blob = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, kind: str, *, target: int | None = None,
            minmax: bool = False) -> int:
        array = np.ascontiguousarray(array)
        comp = _UINT if array.dtype.kind in "ui" else _FLOAT
        array = array.astype("<u4" if comp == _UINT else "<f4")
        offset = len(self.blob)
        self.blob += _pad(array.tobytes(), b"\0")
        view = {"buffer": 0, "byteOffset": offset, "byteLength": array.nbytes}
        if target is not None:
            view["target"] = target
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": comp,
               "count": int(array.shape[0]), "type": kind}
        if minmax:
            flat = array.reshape(array.shape[0], -1).astype(float)
            acc["min"] = flat.min(axis=0).tolist()
            acc["max"] = flat.max(axis=0).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1


def triangle_soup(mesh, positions: np.ndarray, uv: np.ndarray):
    """Unshared vertices per triangle: positions (3T, 3), normals (3T, 3), uv (3T, 2)."""
    tri = mesh.triangles
    p = positions[tri]  # (T, 3, 3)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(n, axis=1)
    n = np.where(length[:, None] > 1e-30, n / np.where(length > 1e-30, length, 1.0)[:, None],
                 [0.0, 0.0, 1.0])
    normals = np.repeat(n, 3, axis=0)
    return p.reshape(-1, 3), normals, uv[tri].reshape(-1, 2)


def glb(doc: dict, blob: bytes) -> bytes:
    """Pack a glTF JSON document and its binary buffer into a GLB container."""
    doc["buffers"] = [{"byteLength": len(blob)}]
    js = _pad(json.dumps(doc, separators=(",", ":"), allow_nan=False).encode(), b" ")
    bin_ = _pad(bytes(blob), b"\0")
    total = 12 + 8 + len(js) + 8 + len(bin_)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(js), b"JSON") + js
            + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_)


def base_document(name: str, paper=None) -> dict:
    asset = {"version": "2.0", "generator": "curvedfold"}
    if paper is not None:  # how to turn TEXCOORD_0 back into the crease pattern in mm
        xmin, ymin, xmax, ymax = paper.bounds
        asset["extras"] = {"curvedfold": {
            "texcoord_0": "crease pattern: x = xmin + u * width, y = ymin + (1 - v) * height (mm)",
            "xmin": xmin, "ymin": ymin, "width": xmax - xmin, "height": ymax - ymin,
            "position_unit": "m"}}
    return {
        "asset": asset,
        "scene": 0,
        "scenes": [{"name": name, "nodes": [0]}],
        "materials": [{"name": "paper", "doubleSided": True,
                       "pbrMetallicRoughness": {"baseColorFactor": [0.95, 0.93, 0.88, 1.0],
                                                "metallicFactor": 0.0, "roughnessFactor": 0.9}}],
    }


def to_bytes(model) -> bytes:
    if is_motion(model):
        return motion_to_bytes(model)
    mesh = finite_mesh(model)
    uv = normalised_uv(mesh, model.paper) * [1.0, -1.0] + [0.0, 1.0]
    pos, nor, tex = triangle_soup(mesh, mesh.vertices_3d * MM, uv)
    b = _Builder()
    a_pos = b.add(pos, "VEC3", target=_ARRAY_BUFFER, minmax=True)
    a_nor = b.add(nor, "VEC3", target=_ARRAY_BUFFER)
    a_tex = b.add(tex, "VEC2", target=_ARRAY_BUFFER)
    a_idx = b.add(np.arange(len(pos), dtype=np.uint32), "SCALAR", target=_ELEMENT_ARRAY_BUFFER,
                  minmax=True)
    name = model_name(model)
    doc = base_document(name, model.paper)
    doc["nodes"] = [{"name": name, "mesh": 0}]
    doc["meshes"] = [{"name": name, "primitives": [{
        "attributes": {"POSITION": a_pos, "NORMAL": a_nor, "TEXCOORD_0": a_tex},
        "indices": a_idx, "material": 0, "mode": 4}]}]
    doc["bufferViews"] = b.views
    doc["accessors"] = b.accessors
    return glb(doc, bytes(b.blob))


def motion_to_bytes(motion) -> bytes:
    """One animation of all frames: morph targets with one-hot LINEAR weights where the
    topology is constant, else a flipbook of one node per frame with STEP scale keys.

    Frames are one second apart divided by the frame rate (24 frames per second).
    """
    meshes = [finite_mesh(m) for m in motion.meshes]
    fps = 24.0
    times = np.arange(len(meshes), dtype=float) / fps
    name = model_name(motion)
    doc = base_document(name, motion.paper)
    b = _Builder()

    def soup(mesh):
        uv = normalised_uv(mesh, motion.paper) * [1.0, -1.0] + [0.0, 1.0]
        return triangle_soup(mesh, mesh.vertices_3d * MM, uv)

    a_time = b.add(times, "SCALAR", minmax=True)
    if motion.constant_topology:
        base_pos, base_nor, base_tex = soup(meshes[0])
        a_pos = b.add(base_pos, "VEC3", target=_ARRAY_BUFFER, minmax=True)
        a_nor = b.add(base_nor, "VEC3", target=_ARRAY_BUFFER)
        a_tex = b.add(base_tex, "VEC2", target=_ARRAY_BUFFER)
        targets = []
        for mesh in meshes[1:]:
            pos, nor, tex = soup(mesh)
            targets.append({"POSITION": b.add(pos - base_pos, "VEC3", target=_ARRAY_BUFFER, minmax=True),
                            "NORMAL": b.add(nor - base_nor, "VEC3", target=_ARRAY_BUFFER),
                            "TEXCOORD_0": b.add(tex - base_tex, "VEC2", target=_ARRAY_BUFFER)})
        n_t = len(targets)
        weights = np.zeros((len(meshes), n_t))
        weights[np.arange(1, len(meshes)), np.arange(n_t)] = 1.0  # frame 0 is the base
        a_w = b.add(weights.reshape(-1), "SCALAR")
        doc["meshes"] = [{"name": name, "weights": [0.0] * n_t, "primitives": [{
            "attributes": {"POSITION": a_pos, "NORMAL": a_nor, "TEXCOORD_0": a_tex},
            "targets": targets, "material": 0, "mode": 4}]}]
        doc["nodes"] = [{"name": name, "mesh": 0}]
        doc["animations"] = [{"name": "fold", "samplers": [
            {"input": a_time, "output": a_w, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}]
    else:
        doc["meshes"], children, samplers, channels = [], [], [], []
        for f, mesh in enumerate(meshes):
            pos, nor, tex = soup(mesh)
            attrs = {"POSITION": b.add(pos, "VEC3", target=_ARRAY_BUFFER, minmax=True),
                     "NORMAL": b.add(nor, "VEC3", target=_ARRAY_BUFFER),
                     "TEXCOORD_0": b.add(tex, "VEC2", target=_ARRAY_BUFFER)}
            doc["meshes"].append({"name": f"{name} frame {f}",
                                  "primitives": [{"attributes": attrs, "material": 0, "mode": 4}]})
            scale = np.zeros((len(meshes), 3))
            scale[f] = 1.0
            samplers.append({"input": a_time, "output": b.add(scale, "VEC3"), "interpolation": "STEP"})
            channels.append({"sampler": f, "target": {"node": f + 1, "path": "scale"}})
            children.append(f + 1)
        doc["nodes"] = [{"name": name, "children": children}] + [
            {"name": f"frame {f}", "mesh": f, "scale": [1.0, 1.0, 1.0] if f == 0 else [0.0, 0.0, 0.0]}
            for f in range(len(meshes))]
        doc["animations"] = [{"name": "fold", "samplers": samplers, "channels": channels}]
    doc["bufferViews"] = b.views
    doc["accessors"] = b.accessors
    return glb(doc, bytes(b.blob))
