"""Files of the RGBD pipeline: images, camera files, captures, point clouds, TOML.

A capture folder (docs/rgbd.md) holds ``rgb.png`` (8-bit RGB), ``depth.png`` (16-bit,
``depth_scale_mm`` mm per unit, 0 where missing; raw depth-camera pixels, or aligned to
the colour image), ``pattern.json`` (the printed dot pattern), optionally ``capture.toml``
(the depth's unit and frame) and ``camera.toml``, and, for synthetic ones, ``truth.json``. The two images carry the same capture id in a PNG text chunk
(``curvedfold-capture``), so that a colour and a depth image of different captures
are refused. Camera files are TOML (``[colour]``, ``[depth]`` with width, height,
fx, fy, cx, cy, distortion; ``[depth_to_colour]`` with rotation and
translation_mm). Every reading error is a one-line :class:`SpecError` naming the
file and, where there is one, the field.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import struct
import tempfile
import tomllib
import zlib
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..errors import SpecError
from . import write_atomic
from ._common import dumps_toml, read_bytes

__all__ = ["CAPTURE_FIELDS", "capture_toml", "dumps_toml", "folder_state", "read_capture_settings", "read_json", "polygon_obj", "read_capture", "read_image", "read_rig", "rig_toml",
           "whole_folder", "write_image", "write_ply"]

_ID_KEY = b"curvedfold-capture"


# -- folders written whole -----------------------------------------------------------------------
#: a file that marks a folder as one this pipeline wrote (so that --overwrite may replace it whole)
FOLDER_MARKERS = ("rgb.png", "summary.json")


def folder_state(path: str | Path) -> str:
    """"absent", "empty", "ours" (a capture or reconstruction: it holds one of
    :data:`FOLDER_MARKERS`), "other" (a folder of something else) or "file"."""
    path = Path(path)
    if not path.exists():
        return "absent"
    if not path.is_dir():
        return "file"
    names = {p.name for p in path.iterdir()}
    if not names:
        return "empty"
    return "ours" if names & set(FOLDER_MARKERS) else "other"


@contextmanager
def whole_folder(path: str | Path):
    """A temporary folder beside ``path`` to write into; when the block ends without error it
    replaces ``path`` by renames (an earlier folder there goes whole, so nothing of it is left
    to be read as part of the new one), and on any error it is removed. A killed process
    leaves only a hidden ``.NAME.*.part`` folder, never a folder that looks complete.

    The caller decides whether ``path`` may be replaced (:func:`folder_state`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part"))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            old = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".old"))
            os.replace(path, old / "folder")
            os.replace(tmp, path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# -- PNG ---------------------------------------------------------------------------------------
def _with_text(png: bytes, key: bytes, value: str) -> bytes:
    """The PNG with a tEXt chunk inserted after its header chunk."""
    data = key + b"\x00" + value.encode("latin-1")
    chunk = struct.pack(">I", len(data)) + b"tEXt" + data + struct.pack(">I", zlib.crc32(b"tEXt" + data))
    ihdr_end = 8 + 8 + 13 + 4
    return png[:ihdr_end] + chunk + png[ihdr_end:]


def _text_chunks(png: bytes) -> dict[bytes, str]:
    out, pos = {}, 8
    while pos + 8 <= len(png):
        length, kind = struct.unpack(">I4s", png[pos:pos + 8])
        if kind == b"tEXt":
            key, _, value = png[pos + 8:pos + 8 + length].partition(b"\x00")
            out[key] = value.decode("latin-1")
        if kind == b"IEND":
            break
        pos += 12 + length
    return out


def write_image(path: str | Path, image: np.ndarray, *, capture_id: str | None = None) -> Path:
    """Write an RGB ``(H, W, 3) uint8`` or grey ``(H, W)`` uint8/uint16 image as PNG."""
    import cv2

    a = np.asarray(image)
    ok, buf = cv2.imencode(".png", a[..., ::-1] if a.ndim == 3 else a)
    if not ok:
        raise SpecError("could not encode the image as PNG", source=str(path))
    data = buf.tobytes()
    if capture_id is not None:
        data = _with_text(data, _ID_KEY, capture_id)
    write_atomic(path, data)
    return Path(path)


def read_image(path: str | Path, *, kind: str, shape: tuple[int, int] | None = None):
    """An image and its capture id: ``kind`` "rgb" (8-bit colour), "depth" (16-bit) or
    "grey" (8-bit); ``shape`` (height, width) when it must match a camera."""
    import cv2

    path = Path(path)
    source = str(path)
    raw = read_bytes(path, "image")
    flags = {"rgb": cv2.IMREAD_COLOR, "depth": cv2.IMREAD_UNCHANGED, "grey": cv2.IMREAD_GRAYSCALE}[kind]
    image = cv2.imdecode(np.frombuffer(raw, dtype=np.uint8), flags)
    if image is None:
        raise SpecError("not a readable image", source=source)
    if kind == "rgb":
        image = image[..., ::-1].copy()
    if kind == "depth" and (image.ndim != 2 or image.dtype != np.uint16):
        raise SpecError(f"expected a 16-bit single-channel depth image (docs/rgbd.md), got "
                        f"{image.dtype} with {1 if image.ndim == 2 else image.shape[2]} channel(s)",
                        source=source)
    if shape is not None and image.shape[:2] != tuple(shape):
        raise SpecError(f"expected {shape[1]} x {shape[0]} pixels (the camera file's size), got "
                        f"{image.shape[1]} x {image.shape[0]}", source=source)
    capture_id = _text_chunks(raw[:1 << 20]).get(_ID_KEY) if raw[:8] == b"\x89PNG\r\n\x1a\n" else None
    return image, capture_id


#: the fields of a capture folder's capture.toml: name -> (type, default, what it says)
CAPTURE_FIELDS = {
    "depth_scale_mm": (float, None, "millimetres per unit of depth.png (1.0 for most SDKs, 0.2 for TUM)"),
    "depth_frame": (str, "depth", '"depth" (raw, the depth camera\'s pixels) or "colour" (aligned to rgb.png)'),
}


def read_capture_settings(folder: str | Path) -> dict:
    """The capture folder's ``capture.toml`` (:data:`CAPTURE_FIELDS`), ``{}`` when there is none."""
    path = Path(folder) / "capture.toml"
    if not path.exists():
        return {}
    source = str(path)
    try:
        data = tomllib.loads(read_bytes(path).decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise SpecError(f"invalid TOML: {err}", source=source) from None
    out = {}
    for key, value in data.items():
        if key not in CAPTURE_FIELDS:
            raise SpecError(f"unknown field; expected one of {', '.join(CAPTURE_FIELDS)}", source=source, path=key)
        if key == "depth_scale_mm":
            out[key] = _number(source, key, value, positive=True)
        elif value not in ("depth", "colour"):
            raise SpecError(f'expected "depth" or "colour", got {value!r}', source=source, path=key)
        else:
            out[key] = value
    return out


def capture_toml(*, depth_scale_mm: float, depth_frame: str) -> str:
    """A capture.toml saying the depth image's unit and frame."""
    return ("# curvedfold capture: how to read depth.png (docs/rgbd.md)\n"
            + dumps_toml({"depth_scale_mm": float(depth_scale_mm), "depth_frame": depth_frame}))


def read_capture(folder: str | Path, rig, *, depth_frame: str = "depth"):
    """``(rgb, depth, pattern dict or None, truth dict or None)`` of a capture folder; the
    depth image must have the depth camera's size, or the colour camera's when
    ``depth_frame`` is "colour" (aligned to the colour image)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise SpecError("expected a capture folder (rgb.png, depth.png)", source=str(folder))
    rgb, id_rgb = read_image(folder / "rgb.png", kind="rgb", shape=(rig.colour.height, rig.colour.width))
    dcam = rig.colour if depth_frame == "colour" else rig.depth
    depth, id_depth = read_image(folder / "depth.png", kind="depth", shape=(dcam.height, dcam.width))
    if id_rgb and id_depth and id_rgb != id_depth:
        raise SpecError(f"depth.png belongs to capture {id_depth!r}, rgb.png to {id_rgb!r}: "
                        "the colour and depth images must come from one capture", source=str(folder))
    pattern = _json(folder / "pattern.json") if (folder / "pattern.json").exists() else None
    truth = _json(folder / "truth.json") if (folder / "truth.json").exists() else None
    return rgb, depth, pattern, truth


def read_json(path: str | Path):
    """A JSON file's data; a one-line :class:`SpecError` naming the file when it cannot be read."""
    return _json(Path(path))


def _json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise SpecError(f"cannot read it as JSON ({err})", source=str(path)) from None


# -- camera files ------------------------------------------------------------------------------
def _number(source, field, v, *, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SpecError(f"expected a number, got {v!r}", source=source, path=field)
    if positive and v <= 0:
        raise SpecError(f"expected a positive number, got {v!r}", source=source, path=field)
    return float(v)


def _camera(source, name, table):
    from ..rgbd.camera import Camera

    if not isinstance(table, dict):
        raise SpecError(f"expected a table [{name}]", source=source, path=name)
    for key in ("width", "height", "fx", "fy", "cx", "cy"):
        if key not in table:
            raise SpecError(f"missing field {key!r}", source=source, path=f"{name}.{key}")
    w = _number(source, f"{name}.width", table["width"], positive=True)
    h = _number(source, f"{name}.height", table["height"], positive=True)
    if w != int(w) or h != int(h):
        raise SpecError("expected whole pixels", source=source, path=f"{name}.width")
    dist = table.get("distortion", [0.0] * 5)
    if not isinstance(dist, list) or len(dist) not in (4, 5):
        raise SpecError(f"expected 4 or 5 distortion coefficients (k1, k2, p1, p2[, k3]), got {dist!r}",
                        source=source, path=f"{name}.distortion")
    d = [_number(source, f"{name}.distortion[{i}]", v) for i, v in enumerate(dist)]
    return Camera(int(w), int(h), _number(source, f"{name}.fx", table["fx"], positive=True),
                  _number(source, f"{name}.fy", table["fy"], positive=True),
                  _number(source, f"{name}.cx", table["cx"]), _number(source, f"{name}.cy", table["cy"]),
                  np.array(d))


def read_rig(path: str | Path, *, depth_required: bool = True):
    """The :class:`~curvedfold.rgbd.camera.Rig` of a camera TOML file.

    With ``depth_required=False`` (depth aligned to the colour image) a file with only a
    ``[colour]`` table is a rig whose depth camera is the colour camera."""
    from ..rgbd.camera import Rig

    source = str(path)
    raw = read_bytes(path)
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise SpecError(f"invalid TOML: {err}", source=source) from None
    unknown = sorted(set(data) - {"colour", "depth", "depth_to_colour"})
    if unknown:
        raise SpecError(f"unknown table [{unknown[0]}]; expected [colour], [depth], [depth_to_colour]",
                        source=source, path=unknown[0])
    if not depth_required and "depth" not in data and "depth_to_colour" not in data:
        if "colour" not in data:
            raise SpecError("missing table [colour]", source=source, path="colour")
        colour = _camera(source, "colour", data["colour"])
        return Rig(colour, colour, np.eye(3), np.zeros(3))
    for name in ("colour", "depth", "depth_to_colour"):
        if name not in data:
            raise SpecError(f"missing table [{name}]", source=source, path=name)
    ext = data["depth_to_colour"]
    rot = ext.get("rotation") if isinstance(ext, dict) else None
    if rot is None or np.shape(rot) != (3, 3):
        raise SpecError(f"expected a 3 x 3 rotation matrix, got {rot!r}", source=source,
                        path="depth_to_colour.rotation")
    R = np.array([[_number(source, f"depth_to_colour.rotation[{i}][{j}]", v) for j, v in enumerate(row)]
                  for i, row in enumerate(rot)])
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise SpecError("expected a rotation (orthonormal, determinant 1)", source=source,
                        path="depth_to_colour.rotation")
    t = ext.get("translation_mm")
    if t is None or np.shape(t) != (3,):
        raise SpecError(f"expected 3 numbers, got {t!r}", source=source, path="depth_to_colour.translation_mm")
    t = np.array([_number(source, f"depth_to_colour.translation_mm[{i}]", v) for i, v in enumerate(t)])
    return Rig(_camera(source, "colour", data["colour"]), _camera(source, "depth", data["depth"]), R, t)


def rig_toml(rig, *, comment: str = "") -> str:
    """A camera file for ``rig``."""
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    return head + dumps_toml(rig.to_dict())


# -- PLY ------------------------------------------------------------------------------------------
def write_ply(path: str | Path, points: np.ndarray, rgb: np.ndarray | None = None) -> Path:
    """An ASCII PLY point cloud (mm), with colours where given (NaN colours written grey)."""
    pts = np.asarray(points, dtype=float)
    head = ["ply", "format ascii 1.0", f"element vertex {len(pts)}", "property float x",
            "property float y", "property float z"]
    rows = [f"{x:.4f} {y:.4f} {z:.4f}" for x, y, z in pts]
    if rgb is not None:
        head += ["property uchar red", "property uchar green", "property uchar blue"]
        c = np.where(np.isfinite(rgb), rgb, 128).clip(0, 255).astype(int)
        rows = [f"{r} {a} {b} {d}" for r, (a, b, d) in zip(rows, c)]
    write_atomic(path, ("\n".join(head + ["end_header"] + rows) + "\n").encode())
    return Path(path)


def polygon_obj(rulings) -> bytes:
    """OBJ of the polygon models of :func:`curvedfold.rgbd.ruled.estimate_rulings`, one group per
    surface (None where a surface has none); faces with fewer than 3 points are left out."""
    obj = ["# curvedfold rgbd polygon model: faces between estimated rulings, least-squares planes (mm,"
           " colour camera frame)"]
    v = 0
    for k, r in enumerate(rulings):
        if r is None:
            continue
        obj.append(f"g surface_{k}")
        for _, xyz, n in r.faces:
            if n < 3:
                continue
            obj += [f"v {x:.4f} {y:.4f} {z:.4f}" for x, y, z in xyz]
            obj.append("f " + " ".join(str(v + i + 1) for i in range(len(xyz))))
            v += len(xyz)
    return ("\n".join(obj) + "\n").encode()
