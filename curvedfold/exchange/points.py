"""Readers of target shapes for ``curvedfold fit``: points or a mesh, in mm.

* PLY (ascii, binary little or big endian): ``element vertex`` with ``x y z`` (any numeric
  type, other properties skipped) and an optional ``element face`` with a list property
  (``vertex_indices`` or ``vertex_index``).
* CSV: one point per row, the first three columns x, y, z; a first row that is not
  numbers is a header; ``#`` comments.
* OBJ: ``v x y z`` vertices and ``f`` faces (``i``, ``i/t``, ``i/t/n``, ``i//n``,
  negative indices); other statements ignored.
* GLB (glTF 2.0 binary): the POSITION and indices of every triangle primitive of the
  default scene's meshes, placed by their nodes' transforms. glTF's unit is the metre
  (curvedfold writes its GLB files in metres), so positions are converted to mm.

These files come from strangers: the file is at most :data:`MAX_BYTES`, at most
:data:`MAX_POINTS` vertices and :data:`MAX_FACES` faces, every index in range, every
coordinate finite; otherwise one :class:`~curvedfold.errors.SpecError` naming the file
and the field (``vertex[12].y``, ``face[3]``, ``accessors[2].count``), well under a
second. :func:`read_target` returns ``(points (n, 3), triangles (m, 3) or None)``.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from ..errors import SpecError
from ._common import read_bytes

__all__ = ["read_target", "MAX_BYTES", "MAX_POINTS", "MAX_FACES", "SUFFIXES"]

MAX_BYTES = 256 * 2**20      #: a target file, bytes
MAX_POINTS = 2_000_000       #: vertices or points of a target
MAX_FACES = 4_000_000        #: faces of a target mesh
SUFFIXES = (".ply", ".csv", ".obj", ".glb")

_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _fail(path, field, message):
    raise SpecError(message, source=str(path), path=field)


def read_target(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Points (n, 3) in mm and triangles (m, 3) (None for a point file) of a target file."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        _fail(path, "", f"expected a target file ending in {', '.join(SUFFIXES)}, got {suffix or 'no suffix'!r}")
    try:
        size = path.stat().st_size
    except OSError:
        size = 0
    if size > MAX_BYTES:
        _fail(path, "", f"expected a file of at most {MAX_BYTES // 2**20} MiB, got {size / 2**20:.0f} MiB")
    data = read_bytes(path, "target file")
    reader = {".ply": _ply, ".csv": _csv, ".obj": _obj, ".glb": _glb}[suffix]
    points, faces = reader(path, data)
    return _checked(path, points, faces)


def _checked(path, points, faces):
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(points) == 0:
        _fail(path, "vertex", "expected at least one point, got none")
    if len(points) > MAX_POINTS:
        _fail(path, "vertex", f"expected at most {MAX_POINTS} points, got {len(points)}")
    bad = np.flatnonzero(~np.all(np.isfinite(points), axis=1))
    if len(bad):
        _fail(path, f"vertex[{bad[0]}]", "expected finite coordinates, got a NaN or infinity")
    if faces is None or len(faces) == 0:
        return points, None
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(faces) > MAX_FACES:
        _fail(path, "face", f"expected at most {MAX_FACES} faces, got {len(faces)}")
    out = np.flatnonzero(np.any((faces < 0) | (faces >= len(points)), axis=1))
    if len(out):
        _fail(path, f"face[{out[0]}]", f"expected vertex indices in 0..{len(points) - 1}, got {faces[out[0]].tolist()}")
    return points, faces


def _fan(rings):
    """Triangles of polygons (lists of indices) by fans."""
    tris = [(r[0], r[i], r[i + 1]) for r in rings for i in range(1, len(r) - 1)]
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


# -- PLY ------------------------------------------------------------------------------------

def _ply(path, data):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        _fail(path, "header", "expected a PLY file (starting 'ply', with 'end_header')")
    eol = data.find(b"\n", end)
    body = data[eol + 1 if eol >= 0 else len(data):]
    lines = data[:end].decode("ascii", "replace").splitlines()
    fmt, elements = None, []
    for i, line in enumerate(lines):
        words = line.split()
        if not words or words[0] in ("ply", "comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3:
            try:
                count = int(words[2])
            except ValueError:
                _fail(path, f"header line {i + 1}", f"expected an element count, got {words[2]!r}")
            if count < 0 or count > MAX_FACES:
                _fail(path, f"element {words[1]}", f"expected a count in 0..{MAX_FACES}, got {count}")
            elements.append([words[1], count, []])
        elif words[0] == "property" and elements:
            if words[1] == "list" and len(words) == 5:
                if words[2] not in _PLY_TYPES or words[3] not in _PLY_TYPES:
                    _fail(path, f"property {words[4]}", f"unknown PLY type in {line.strip()!r}")
                elements[-1][2].append((words[4], "list", words[2], words[3]))
            elif len(words) == 3 and words[1] in _PLY_TYPES:
                elements[-1][2].append((words[2], _PLY_TYPES[words[1]]))
            else:
                _fail(path, f"header line {i + 1}", f"expected 'property TYPE NAME', got {line.strip()!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        _fail(path, "format", f"expected ascii, binary_little_endian or binary_big_endian, got {fmt!r}")
    names = [e[0] for e in elements]
    if "vertex" not in names:
        _fail(path, "element vertex", "expected an element 'vertex'")
    if fmt == "ascii":
        return _ply_ascii(path, body, elements)
    return _ply_binary(path, body, elements, "<" if fmt == "binary_little_endian" else ">")


def _xyz_columns(path, props):
    names = [p[0] for p in props]
    for axis in "xyz":
        if axis not in names:
            _fail(path, f"vertex.{axis}", f"expected a vertex property {axis!r}, got {names}")
    return [names.index(a) for a in "xyz"]


def _ply_ascii(path, body, elements):
    rows = body.decode("ascii", "replace").split("\n")
    at, points, faces = 0, None, None
    for name, count, props in elements:
        chunk = rows[at:at + count]
        at += count
        if len(chunk) < count:
            _fail(path, f"element {name}", f"expected {count} rows, got {len(chunk)}")
        if name == "vertex":
            cols = _xyz_columns(path, props)
            try:
                table = np.array([r.split()[:len(props)] for r in chunk], dtype=float)
            except ValueError:
                _fail(path, "vertex", "expected numbers in every vertex row")
            if table.ndim != 2 or table.shape[1] < len(props):
                _fail(path, "vertex", f"expected {len(props)} numbers in every vertex row")
            points = table[:, cols]
        elif name == "face":
            rings = []
            for j, r in enumerate(chunk):
                w = r.split()
                try:
                    k = int(w[0])
                    rings.append([int(v) for v in w[1:1 + k]])
                except (ValueError, IndexError):
                    _fail(path, f"face[{j}]", f"expected a count and that many indices, got {r.strip()!r}")
                if len(rings[-1]) != k or k < 3:
                    _fail(path, f"face[{j}]", f"expected at least 3 indices, as many as the count, got {r.strip()!r}")
            faces = _fan(rings)
    return points, faces


def _ply_binary(path, body, elements, order):
    at, points, faces = 0, None, None
    for name, count, props in elements:
        if any(len(p) == 4 for p in props):
            if len(props) != 1:
                _fail(path, f"element {name}", "expected a list element with one property")
            _, _, count_t, index_t = props[0]
            ct, it = np.dtype(order + _PLY_TYPES[count_t]), np.dtype(order + _PLY_TYPES[index_t])
            if count == 0:
                continue
            if at + ct.itemsize > len(body):
                _fail(path, f"element {name}", "expected more data (the file ends early)")
            k = int(np.frombuffer(body, ct, 1, at)[0])
            row = np.dtype([("n", ct), ("i", it, (max(k, 1),))])
            if at + row.itemsize * count > len(body):
                _fail(path, f"element {name}", "expected more data (the file ends early)")
            table = np.frombuffer(body, row, count, at)
            if k < 3 or np.any(table["n"] != k):
                _fail(path, f"{name}[{int(np.argmax(table['n'] != k))}]",
                      f"expected every face with the same count (>= 3) as the first, {k}")
            at += row.itemsize * count
            if name == "face":
                idx = table["i"].astype(np.int64)
                faces = np.concatenate([idx[:, [0, i, i + 1]] for i in range(1, k - 1)])
            continue
        row = np.dtype([(p[0], order + p[1]) for p in props])
        if at + row.itemsize * count > len(body):
            _fail(path, f"element {name}", f"expected {count} rows of {row.itemsize} bytes (the file ends early)")
        table = np.frombuffer(body, row, count, at)
        at += row.itemsize * count
        if name == "vertex":
            _xyz_columns(path, props)
            points = np.stack([table[a].astype(float) for a in "xyz"], axis=1)
    return points, faces


# -- CSV, OBJ -------------------------------------------------------------------------------

def _csv(path, data):
    rows = []
    for i, line in enumerate(data.decode("utf-8", "replace").splitlines()):
        line = line.split("#")[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.replace(";", ",").split(",")]
        try:
            xyz = [float(c) for c in cells[:3]]
        except ValueError:
            if not rows and i == 0:
                continue  # a header
            _fail(path, f"row {i + 1}", f"expected numbers x, y, z, got {line[:60]!r}")
        if len(cells) < 3:
            _fail(path, f"row {i + 1}", f"expected 3 columns x, y, z, got {len(cells)}")
        rows.append(xyz)
        if len(rows) > MAX_POINTS:
            _fail(path, "row", f"expected at most {MAX_POINTS} points")
    return np.array(rows, dtype=float).reshape(-1, 3), None


def _obj(path, data):
    verts, rings = [], []
    for i, line in enumerate(data.decode("utf-8", "replace").splitlines()):
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            try:
                verts.append([float(x) for x in w[1:4]])
            except ValueError:
                _fail(path, f"line {i + 1}", f"expected 'v x y z', got {line[:60]!r}")
            if len(verts[-1]) != 3:
                _fail(path, f"line {i + 1}", f"expected 'v x y z', got {line[:60]!r}")
            if len(verts) > MAX_POINTS:
                _fail(path, "v", f"expected at most {MAX_POINTS} vertices")
        elif w[0] == "f":
            try:
                ring = [int(x.split("/")[0]) for x in w[1:]]
            except ValueError:
                _fail(path, f"line {i + 1}", f"expected 'f i j k ...', got {line[:60]!r}")
            if len(ring) < 3:
                _fail(path, f"line {i + 1}", f"expected a face of at least 3 vertices, got {len(ring)}")
            n = len(verts)
            rings.append([r - 1 if r > 0 else n + r for r in ring])
            if len(rings) > MAX_FACES:
                _fail(path, "f", f"expected at most {MAX_FACES} faces")
    return np.array(verts, dtype=float).reshape(-1, 3), _fan(rings) if rings else None


# -- GLB ------------------------------------------------------------------------------------

_COMPONENT = {5120: "i1", 5121: "u1", 5122: "i2", 5123: "u2", 5125: "u4", 5126: "f4"}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def _glb(path, data):
    if len(data) < 20 or data[:4] != b"glTF":
        _fail(path, "header", "expected a binary glTF file (magic 'glTF')")
    _, _, length = struct.unpack_from("<4sII", data, 0)
    chunks, at = {}, 12
    while at + 8 <= min(length, len(data)):
        size, kind = struct.unpack_from("<II", data, at)
        chunks.setdefault(kind, data[at + 8:at + 8 + size])
        at += 8 + size
    if 0x4E4F534A not in chunks:
        _fail(path, "JSON", "expected a JSON chunk")
    try:
        doc = json.loads(chunks[0x4E4F534A].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        _fail(path, "JSON", f"expected valid JSON ({err})")
    binary = chunks.get(0x004E4942, b"")

    def accessor(i, field):
        try:
            acc = doc["accessors"][i]
            view = doc["bufferViews"][acc["bufferView"]]
            count, width = int(acc["count"]), _WIDTH[acc["type"]]
            dt = np.dtype("<" + _COMPONENT[acc["componentType"]])
        except (KeyError, IndexError, TypeError, ValueError):
            _fail(path, field, f"expected a valid accessor {i}")
        if count < 0 or count > MAX_FACES * 3:
            _fail(path, f"accessors[{i}].count", f"expected at most {MAX_FACES * 3}, got {count}")
        stride = int(view.get("byteStride", 0)) or dt.itemsize * width
        start = int(view.get("byteOffset", 0)) + int(acc.get("byteOffset", 0))
        need = start + stride * max(count - 1, 0) + dt.itemsize * width
        if count and need > len(binary):
            _fail(path, f"accessors[{i}]", "expected its data inside the binary chunk")
        if count == 0:
            return np.zeros((0, width))
        raw = np.lib.stride_tricks.as_strided(np.frombuffer(binary, np.uint8, need - start, start),
                                              (count, dt.itemsize * width), (stride, 1))
        return np.ascontiguousarray(raw).view(dt).reshape(count, width)

    def local(node):
        if "matrix" in node:
            return np.array(node["matrix"], dtype=float).reshape(4, 4).T
        from scipy.spatial.transform import Rotation

        m = np.eye(4)
        m[:3, :3] = Rotation.from_quat(node.get("rotation", [0, 0, 0, 1])).as_matrix() * np.array(node.get("scale", [1, 1, 1]))
        m[:3, 3] = node.get("translation", [0, 0, 0])
        return m

    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [{"nodes": list(range(len(nodes)))}])
    roots = scenes[int(doc.get("scene", 0))].get("nodes", []) if scenes else []
    points, faces, base = [], [], 0
    stack = [(r, np.eye(4)) for r in roots]
    seen = 0
    while stack:
        idx, parent = stack.pop()
        seen += 1
        if seen > 100_000 or not 0 <= idx < len(nodes):
            _fail(path, f"nodes[{idx}]", "expected a node tree of existing nodes")
        node = nodes[idx]
        m = parent @ local(node)
        stack.extend((c, m) for c in node.get("children", []))
        if "mesh" not in node:
            continue
        for k, prim in enumerate(doc["meshes"][node["mesh"]].get("primitives", [])):
            if prim.get("mode", 4) != 4 or "POSITION" not in prim.get("attributes", {}):
                continue
            pos = accessor(prim["attributes"]["POSITION"], f"meshes[{node['mesh']}].primitives[{k}].POSITION")
            pos = pos[:, :3] @ m[:3, :3].T + m[:3, 3]
            idx3 = (accessor(prim["indices"], f"meshes[{node['mesh']}].primitives[{k}].indices").ravel().astype(np.int64)
                    if "indices" in prim else np.arange(len(pos)))
            if len(idx3) % 3:
                _fail(path, f"meshes[{node['mesh']}].primitives[{k}].indices", "expected a multiple of 3 indices")
            points.append(pos)
            faces.append(idx3.reshape(-1, 3) + base)
            base += len(pos)
    if not points:
        _fail(path, "meshes", "expected a triangle mesh with POSITION in the default scene")
    return 1000.0 * np.vstack(points), np.vstack(faces)
