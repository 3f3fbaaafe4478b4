"""Exporters, one module per format, behind one registry.

Each format module has ``to_bytes(model)``; :func:`export` picks the format by
the file's extension and writes atomically (a temporary file in the same
folder, then a rename), so a failed export never leaves a partial file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import ExportError, OutputError, SpecError

__all__ = ["export", "to_bytes", "write_outputs", "FORMATS", "format_for", "output_path", "make_folder", "write_atomic"]

#: extension -> module name
FORMATS = {".obj": "obj", ".glb": "gltf", ".svg": "svg", ".fold": "fold", ".json": "report",
           ".txt": "report_text", ".csv": "report_csv",
           ".png": "png", ".html": "html"}


def format_for(path: str | Path) -> str:
    """The format name for a path, by its extension."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ExportError(f"{path}: unknown extension {suffix!r}; expected one of {', '.join(FORMATS)}")
    return FORMATS[suffix]


def to_bytes(obj, fmt: str, *, min_edge_mm: float | None = None) -> bytes:
    """Serialise ``obj`` (a FoldModel) in format ``fmt`` (a value of :data:`FORMATS`).

    ``min_edge_mm``: the shortest edge of a crease pattern (SVG, FOLD; mesh hygiene,
    :data:`curvedfold.hygiene.MIN_EDGE_MM` by default); other formats ignore it."""
    from importlib import import_module

    if fmt == "report_text":
        return (obj.report().to_text() + "\n").encode()
    if fmt == "report_csv":
        from ._common import is_motion
        from .report import csv_bytes

        if not is_motion(obj):
            raise ExportError("a .csv file holds one row per frame of a fold motion; for a model"
                              " write .json or .txt")
        return csv_bytes(obj)
    if fmt in ("svg", "fold"):
        return import_module(f"{__name__}.{fmt}").to_bytes(obj, min_edge_mm=min_edge_mm)
    return import_module(f"{__name__}.{fmt}").to_bytes(obj)


def output_path(out_dir: str | Path, name: str, suffix: str) -> Path:
    """``out_dir/NAME+suffix``, the one way an output path is composed from a design name.

    The name must keep the design-name rule (:func:`curvedfold.spec.name_problem`), a
    :class:`SpecError` naming ``name`` otherwise; the path is checked to lie directly in
    ``out_dir`` whatever ``name`` and ``suffix`` hold.
    """
    from ..spec import name_problem

    problem = name_problem(name)
    if problem:
        raise SpecError(problem, path="name")
    out_dir = Path(out_dir)
    path = out_dir / f"{name}{suffix}"
    if (os.path.normpath(path.parent) != os.path.normpath(out_dir) or path.name in ("", ".", "..")
            or os.sep in path.name or (os.altsep and os.altsep in path.name)):
        raise SpecError(f"the output {path.name!r} would not lie in {str(out_dir)!r}", path="name")
    return path


def make_folder(folder: str | Path) -> Path:
    """Create ``folder`` (and its parents) if missing; an :class:`OutputError` naming it when it
    cannot be (a parent is a file, no permission)."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"{folder}: cannot create the output folder"
                          f" ({err.strerror or err})") from None
    if not folder.is_dir():
        raise OutputError(f"{folder}: cannot create the output folder (a file has that name)")
    return folder


def write_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename: the file is written
    whole or not at all. An :class:`OutputError` naming the path when it cannot be written."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=PARTIAL_SUFFIX)
    except OSError as err:
        raise OutputError(f"{path}: cannot write ({err.strerror or err})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as err:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(err, OSError):
            raise OutputError(f"{path}: cannot write ({err.strerror or err})") from None
        raise


PARTIAL_SUFFIX = ".part"


def remove_partial_files(folder: str | Path) -> list[Path]:
    """Delete temporary files that an interrupted :func:`write_atomic` left in ``folder``."""
    removed = []
    for p in Path(folder).glob(f".*{PARTIAL_SUFFIX}"):
        try:
            p.unlink()
            removed.append(p)
        except OSError:
            pass
    return removed


def write_outputs(obj, targets) -> list[Path]:
    """Write ``obj`` to every path of ``targets`` in the format its extension names: every
    output is made before any is written, each written whole (:func:`write_atomic`)."""
    blobs = [to_bytes(obj, format_for(t)) for t in targets]
    for t, blob in zip(targets, blobs):
        write_atomic(t, blob)
    return [Path(t) for t in targets]


def up_to_date(targets, source: str | Path) -> bool:
    """All ``targets`` exist and are newer than ``source``."""
    try:
        t0 = Path(source).stat().st_mtime_ns
        return all(Path(t).stat().st_mtime_ns >= t0 for t in targets)
    except OSError:
        return False


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def export(obj, path: str | Path, *, min_edge_mm: float | None = None) -> Path:
    """Write ``obj`` to ``path`` in the format its extension names; returns the path.
    ``min_edge_mm``: see :func:`to_bytes`."""
    data = to_bytes(obj, format_for(path), min_edge_mm=min_edge_mm)
    write_atomic(path, data)
    return Path(path)
