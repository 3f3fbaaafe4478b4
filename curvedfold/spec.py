"""Spec files, version 1 (DESIGN.md): TOML or JSON with the same structure.

Every error is a :class:`~curvedfold.errors.SpecError` whose message is one
line naming the file, the field path (``crease[0].alpha_deg[2]``), what was
expected and what came; an unknown key is named with the closest valid one.
Angles are degrees in specs and radians in the Python API.

The schema is small and declared below as plain tables of field checkers,
which keeps the messages exact and the import cheap.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .crease import Crease
from .developability import Tolerance
from .errors import GeometryError, SpecError
from .exchange._common import read_bytes
from .paper import Paper

if TYPE_CHECKING:
    from .model import FoldModel
    from .multicrease import Sheet
    from .rotational import RotationalDesign

__all__ = ["Spec", "RotationalSpec", "load_spec", "read_spec", "read_spec_data", "spec_from_dict",
           "SPEC_VERSION", "NAME_MAX", "check_name", "name_problem", "MAX_DEPTH"]

SPEC_VERSION = 1

#: the longest design name; every output file name (NAME + the longest suffix, ".motion.fold",
#: and the temporary prefix and suffix of an atomic write) stays under the 255 bytes of a file name
NAME_MAX = 200
#: the characters a design name may hold (ASCII): letters, digits and ``-_.+=`` (``+`` and
#: ``=`` because a sweep names its designs ``base__c0_alpha_deg1=30`` and ``1e+06``)
NAME_CHARACTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.+=")
#: deepest nesting of tables and lists a spec file may have (a spec needs 4)
MAX_DEPTH = 32
#: largest spec file read, checked before it is parsed (TOML parses at about 3 MB/s here, so a
#: file at the bound is read in well under a second; every field bound fits in it but a
#: sheet whose 16 added creases all carry 10,000-point polylines)
MAX_SPEC_BYTES = 2 * 1024 * 1024

# -- limits ---------------------------------------------------------------------------------
# Upper bounds of every size a spec or an option can set, chosen so that the largest accepted
# input runs within 24 GiB on a 2-core machine (docs/untrusted-input.md has the table and the
# measurements). A value beyond one is a one-line SpecError naming the field and the bound,
# raised before any work.

#: samples of one crease (the ruling-crossing flags are 2 N^2 bytes: 200 MB at 10^4)
SAMPLES_MAX = 10_000
#: control values in one list (k2d, alpha_deg, ...; the spline weights are C x samples)
CONTROL_MAX = 1_000
#: vertices of a paper polygon (ray casts are rulings x edges: 2 * 10^4 x 2 * 10^3)
POLYGON_MAX = 2_000
#: points of an added crease's polyline or of a trim curve
POINTS_MAX = 10_000
#: added creases and trims of one sheet
CREASES_MAX = 16
TRIMS_MAX = 16
#: frames of a fold motion, and frames x samples^2 (the crossing flags of every frame, bytes / 2)
FRAMES_MAX = 1_000
FRAME_WORK_MAX = 2 * 10**9
#: designs of one sweep (the product of the --set value counts)
SWEEP_MAX = 100_000
#: evaluations of an added crease's optimisation
EVALUATIONS_MAX = 100_000
#: rotational designs: segments, samples of a segment, frames
SEGMENTS_MAX = 64
ROTATIONAL_SAMPLES_MAX = 2_000
ROTATIONAL_FRAMES_MAX = 200
#: physical magnitudes: any length or coordinate in mm, at most 100 m
LENGTH_MAX_MM = 1e5
#: the shortest crease, sheet side or sample spacing the numerics resolve, mm
LENGTH_MIN_MM = 1e-2
SPACING_MIN_MM = 1e-3
#: curvature and torsion: |k| * length at most this (about 160 turns along the crease) ...
TURNS_MAX = 1_000.0
#: ... and at most pi radians of turning per sample interval (beyond, the samples alias)
TURN_PER_SAMPLE_MAX = math.pi
#: angles in degrees: headings up to 100 turns either way
HEADING_MAX_DEG = 36_000.0


def name_problem(name: Any) -> str | None:
    """Why ``name`` breaks the design-name rule (docs/untrusted-input.md), or None.

    The rule: a string of 1 to :data:`NAME_MAX` ASCII letters, digits and ``-_.+=``, not
    starting with a dot and holding no ``..``. So a name is always one file name inside
    the output folder: no path separators, no control characters, no hidden files.
    """
    if not isinstance(name, str):
        return f"expected a design name (a string), got {_describe(name)}"
    if not name:
        return "expected a design name of at least 1 character, got an empty string"
    if len(name) > NAME_MAX:
        return f"expected a design name of at most {NAME_MAX} characters, got {len(name)}"
    bad = sorted({c for c in name if c not in NAME_CHARACTERS})
    if bad:
        shown = ", ".join(repr(c) for c in bad[:5])
        return (f"expected a design name of letters, digits and -_.+= only, got {shown}"
                f" in {name[:40]!r}{'...' if len(name) > 40 else ''}")
    if name.startswith("."):
        return f"expected a design name not starting with '.', got {name[:40]!r}"
    if ".." in name:
        return f"expected a design name without '..', got {name[:40]!r}"
    return None


def check_name(name: Any, *, source: str = "<spec>", path: str = "name") -> str:
    """``name`` if it keeps the design-name rule (:func:`name_problem`), else a SpecError naming ``path``."""
    problem = name_problem(name)
    if problem:
        raise SpecError(problem, source=source, path=path)
    return name


def _same(v):
    return v


@dataclass(frozen=True)
class Field:
    """One spec field: its name in a spec file and in the Python API, its unit, the conversion
    from the spec's unit to the API's, and its documented bound (docs/untrusted-input.md)."""

    spec: str                  #: path in a spec file, tables included: ``rectify.width_i_mm``
    api: str                   #: keyword of the Python API: ``width_i``
    unit: str                  #: unit in the spec file
    bound: str                 #: what the spec checker accepts
    to_api: Callable = _same   #: spec value -> API value (degrees -> radians)
    from_api: Callable = _same  #: API value -> spec value
    aliases: tuple = ()        #: other API names of the same field (``alpha_mid``)


def _rad(v):
    return np.radians(v) if isinstance(v, (list, tuple, np.ndarray)) else math.radians(v)


def _deg(v):
    return np.degrees(v) if isinstance(v, (list, tuple, np.ndarray)) else math.degrees(v)


_CURVATURE = ("at most CONTROL_MAX values; |value| <= min(TURNS_MAX / length,"
              " pi (samples - 1) / length)")

#: THE table of spec fields: every spec <-> API name, unit and conversion goes through it
FIELDS: tuple[Field, ...] = (
    Field("name", "name", "", "the design-name rule: 1..NAME_MAX of [A-Za-z0-9-_.+=], no leading"
          " '.', no '..'"),
    Field("paper.width", "width", "mm", "LENGTH_MIN_MM .. LENGTH_MAX_MM"),
    Field("paper.height", "height", "mm", "LENGTH_MIN_MM .. LENGTH_MAX_MM"),
    Field("paper.polygon", "points", "mm", "3 .. POLYGON_MAX vertices; |x|, |y| <= LENGTH_MAX_MM"),
    Field("crease[].samples", "samples", "", "3 .. SAMPLES_MAX; spacing length / (samples - 1) >="
          " SPACING_MIN_MM"),
    Field("crease[].length", "length", "mm", "LENGTH_MIN_MM .. LENGTH_MAX_MM"),
    Field("crease[].start", "start", "mm", "|x|, |y| <= LENGTH_MAX_MM"),
    Field("crease[].heading_deg", "heading", "deg", "|heading| <= HEADING_MAX_DEG", _rad, _deg),
    Field("crease[].k2d", "k2d", "1/mm", _CURVATURE),
    Field("crease[].k", "k", "1/mm", _CURVATURE),
    Field("crease[].tau", "tau", "1/mm", _CURVATURE),
    Field("crease[].alpha_deg", "alpha", "deg", "(0, 90); at most CONTROL_MAX values", _rad, _deg,
          aliases=("alpha_mid",)),
    Field("crease[].beta_left_deg", "beta_left", "deg", "(0, 180); at most CONTROL_MAX values", _rad, _deg),
    Field("crease[].beta_right_deg", "beta_right", "deg", "(0, 180); at most CONTROL_MAX values", _rad, _deg),
    Field("crease[].rectify.width_i_mm", "width_i", "mm", "> 0, <= LENGTH_MAX_MM"),
    Field("crease[].rectify.width_ii_mm", "width_ii", "mm", "> 0, <= LENGTH_MAX_MM"),
    Field("crease[].on", "on", "", "0 .. CREASES_MAX; at most CREASES_MAX added creases"),
    Field("crease[].points", "points", "mm", "2 .. POINTS_MAX points; |x|, |y| <= LENGTH_MAX_MM"),
    Field("crease[].optimize.step_mm", "step", "mm", "> 0, <= LENGTH_MAX_MM"),
    Field("crease[].optimize.max_evaluations", "max_evaluations", "", "1 .. EVALUATIONS_MAX"),
    Field("trim[].points", "points", "mm", "2 .. POINTS_MAX points; at most TRIMS_MAX trims"),
    Field("motion.frames", "frames", "", "2 .. FRAMES_MAX; frames x samples^2 <= FRAME_WORK_MAX"
          " (also --frames)"),
    Field("motion.alpha_max_deg", "alpha_max", "deg", "(0, 90)", _rad, _deg),
    Field("rotational.segments", "n", "", "3 .. SEGMENTS_MAX"),
    Field("rotational.samples", "samples", "", "20 .. ROTATIONAL_SAMPLES_MAX"),
    Field("rotational.frames", "frames", "", "2 .. ROTATIONAL_FRAMES_MAX"),
    Field("rotational.radius", "radius", "mm", "LENGTH_MIN_MM .. LENGTH_MAX_MM"),
    Field("rotational.k2d", "k2d", "1/mm", "|k2d| <= TURNS_MAX / radius; at most CONTROL_MAX values"),
    Field("rotational.gap_bound_mm", "gap_bound", "mm", "> 0, <= LENGTH_MAX_MM"),
    Field("rotational.keyframe[].tau", "tau", "1/mm", "|tau| <= TURNS_MAX / radius"),
    Field("--set (sweep)", "sweep_grid", "", "at most SWEEP_MAX designs"),
)


def _leaf(spec_path: str) -> str:
    return spec_path.rsplit(".", 1)[-1]


def api_name(spec_key: str) -> str:
    """The API keyword of a spec field (``alpha_deg`` -> ``alpha``, ``width_i_mm`` -> ``width_i``)."""
    for f in FIELDS:
        if _leaf(f.spec) == spec_key:
            return f.api
    return spec_key


def spec_name(api_key: str, *, within: str = "crease[]") -> str:
    """The spec field of an API keyword (``alpha`` or ``alpha_mid`` -> ``alpha_deg``);
    dotted keys (``rectify.width_i``) map their last part. ``within`` picks the table."""
    head, _, last = api_key.rpartition(".")
    for f in FIELDS:
        if f.spec.startswith(within) and last in (f.api, *f.aliases):
            return f"{head}.{_leaf(f.spec)}" if head else _leaf(f.spec)
    return api_key


def to_api(spec_key: str, value):
    """A spec value in the API's unit (``alpha_deg`` degrees -> radians)."""
    for f in FIELDS:
        if _leaf(f.spec) == spec_key:
            return f.to_api(value)
    return value


def from_api(api_key: str, value, *, within: str = "crease[]"):
    """``(spec key, value in the spec's unit)`` of an API keyword and value."""
    key = spec_name(api_key, within=within)
    for f in FIELDS:
        if f.spec.startswith(within) and _leaf(f.spec) == key:
            return key, f.from_api(value)
    return key, value


def _resolve(text: str) -> str:
    return re.sub(r"\b[A-Z][A-Z_]+\b", lambda m: _constant(m.group(0)), text)


def _constant(name: str) -> str:
    value = globals().get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return name
    return f"{value:g}" if isinstance(value, float) else f"{value:,}".replace(",", "_")


def fields_markdown() -> str:
    """The table of :data:`FIELDS` as Markdown, bounds with their values (docs/untrusted-input.md)."""
    rows = ["| spec field | API name | unit | bound |", "|---|---|---|---|"]
    rows += [f"| `{f.spec}` | `{f.api}` | {f.unit or '-'} | {_resolve(f.bound).replace('|', chr(92) + '|')} |"
             for f in FIELDS]
    return "\n".join(rows) + "\n"


class _Invalid(Exception):
    def __init__(self, path: str, message: str) -> None:
        self.path, self.message = path, message


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, int) and value.bit_length() > 64:
        return f"an integer of {value.bit_length()} bits"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value[:60]!r}" + ("..." if len(value) > 60 else "")
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def _number(path, v, *, positive=False, minimum=None, maximum=None):
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 1e300:
        raise _Invalid(path, f"expected a finite number, got an integer of {v.bit_length()} bits")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _Invalid(path, f"expected a finite number, got {_describe(v)}")
    if positive and not v > 0:
        raise _Invalid(path, f"expected a number > 0, got {v!r}")
    if minimum is not None and v < minimum:
        raise _Invalid(path, f"expected a number >= {minimum}, got {v!r}")
    if maximum is not None and abs(v) > maximum:
        raise _Invalid(path, f"expected a magnitude of at most {maximum:g} (the bound of this"
                       f" field), got {v!r}")
    return float(v)


def _integer(path, v, *, minimum=None, maximum=None):
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        else:
            raise _Invalid(path, f"expected a whole number, got {_describe(v)}")
    if minimum is not None and v < minimum:
        raise _Invalid(path, f"expected a whole number >= {minimum}, got {_describe(v)}")
    if maximum is not None and v > maximum:
        raise _Invalid(path, f"expected a whole number <= {maximum} (the bound of this field),"
                       f" got {_describe(v)}")
    return v


def _name(path, v):
    problem = name_problem(v)
    if problem:
        raise _Invalid(path, problem)
    return v


def _default_name(source: str, fallback: str) -> str:
    """The design name a spec without ``name`` gets: its file name up to the first dot."""
    if source == "<spec>":
        return fallback
    name = Path(source).name.split(".")[0]
    problem = name_problem(name)
    if problem:
        raise _Invalid("name", f"the file name gives no valid design name ({problem}); set name")
    return name


def _string(path, v):
    if not isinstance(v, str) or not v:
        raise _Invalid(path, f"expected a non-empty string, got {_describe(v)}")
    return v


def _choice(*options):
    def check(path, v):
        if v not in options:
            raise _Invalid(path, f"expected one of {', '.join(repr(o) for o in options)}, got {_describe(v)}")
        return v
    return check


def _numbers(path, v, *, min_len=2, max_len=CONTROL_MAX, maximum=None):
    if not isinstance(v, list):
        raise _Invalid(path, f"expected a list of at least {min_len} numbers, got {_describe(v)}")
    if len(v) < min_len:
        raise _Invalid(path, f"expected at least {min_len} control values, got {len(v)}")
    if len(v) > max_len:
        raise _Invalid(path, f"expected at most {max_len} control values (the bound of this"
                       f" field), got {len(v)}")
    return [_number(f"{path}[{i}]", x, maximum=maximum) for i, x in enumerate(v)]


def _point(path, v):
    if not isinstance(v, list) or len(v) != 2:
        raise _Invalid(path, f"expected a point [x, y], got {_describe(v)}")
    return [_number(f"{path}[{i}]", x, maximum=LENGTH_MAX_MM) for i, x in enumerate(v)]


def _points(path, v):
    if not isinstance(v, list) or len(v) < 3:
        raise _Invalid(path, f"expected a list of at least 3 points [x, y], got {_describe(v)}")
    if len(v) > POLYGON_MAX:
        raise _Invalid(path, f"expected at most {POLYGON_MAX} vertices (the bound of this field),"
                       f" got {len(v)}")
    return [_point(f"{path}[{i}]", p) for i, p in enumerate(v)]


def _length(path, v):
    v = _number(path, v, positive=True, maximum=LENGTH_MAX_MM)
    if v < LENGTH_MIN_MM:
        raise _Invalid(path, f"expected at least {LENGTH_MIN_MM:g} mm (shorter is below what the"
                       f" numerics resolve), got {v!r}")
    return v


def _positive(path, v):
    return _number(path, v, positive=True)


def _mm(path, v):
    """A positive length in mm up to :data:`LENGTH_MAX_MM`."""
    return _number(path, v, positive=True, maximum=LENGTH_MAX_MM)


def _boolean(path, v):
    if not isinstance(v, bool):
        raise _Invalid(path, f"expected true or false, got {_describe(v)}")
    return v


def _rectify(path, v):
    """``rectify = true`` or a table of the steps and parameters of chapter 7."""
    if isinstance(v, bool):
        return {} if v else None
    fields = {"alpha": _boolean, "tau": _boolean, "eliminate": _boolean, "threshold": _positive,
              "bezier": lambda p, x: _number(p, x, positive=True, maximum=LENGTH_MAX_MM),
              "width_i_mm": _mm, "width_ii_mm": _mm}
    return _table(path, v, fields)


def _polyline(min_len):
    def check(path, v):
        if not isinstance(v, list) or len(v) < min_len:
            raise _Invalid(path, f"expected a list of at least {min_len} points [x, y], got {_describe(v)}")
        if len(v) > POINTS_MAX:
            raise _Invalid(path, f"expected at most {POINTS_MAX} points (the bound of this field),"
                           f" got {len(v)}")
        return [_point(f"{path}[{i}]", p) for i, p in enumerate(v)]
    return check


def _control_points(path, v):
    if not isinstance(v, list) or len(v) != 6:
        raise _Invalid(path, f"expected 6 control points [x, y] (cubic B-spline, knots"
                       f" 0,0,0,0,1,2,3,3,3,3), got {_describe(v)}")
    return [_point(f"{path}[{i}]", p) for i, p in enumerate(v)]


def _optimize(path, v):
    from .multicrease import COSTS

    costs = _choice(*COSTS)
    fields = {"cost": costs, "then": costs, "method": _string, "step_mm": _mm,
              "max_evaluations": lambda p, x: _integer(p, x, minimum=1, maximum=EVALUATIONS_MAX)}
    return _table(path, v, fields)


_ADDED = {
    "mode": _choice("added"),
    "on": lambda p, v: _integer(p, v, minimum=0, maximum=CREASES_MAX),
    "side": _choice("left", "right"),
    "points": _polyline(2),
    "control_points": _control_points,
    "assignment": _choice("mountain", "valley"),
    "optimize": _optimize,
}
_TRIM = {"points": _polyline(2)}

_CREASE_COMMON: dict[str, Callable] = {
    "mode": _choice("2d", "3d", "curves", "rulings", "added"),
    "samples": lambda p, v: _integer(p, v, minimum=3, maximum=SAMPLES_MAX),
    "length": _length,
    "start": _point,
    "heading_deg": lambda p, v: _number(p, v, maximum=HEADING_MAX_DEG),
    "assignment": _choice("mountain", "valley"),
    "rectify": _rectify,
}
_CREASE_MODE: dict[str, dict[str, Callable]] = {
    "2d": {"k2d": _numbers, "alpha_deg": _numbers, "tau": _numbers},
    "3d": {"k": _numbers, "tau": _numbers, "alpha_deg": _numbers},
    "curves": {"k2d": _numbers, "k": _numbers, "tau": _numbers},
    "rulings": {"k2d": _numbers, "beta_left_deg": _numbers, "beta_right_deg": _numbers,
                "alpha_deg": _number},
}
_PAPER = {"width": _length, "height": _length, "polygon": _points}
_TOLERANCE = {
    "angle_rad": _positive,
    "flatness_mm": _positive,
    "isometry_mm": _positive,
    "crossings": lambda p, v: _integer(p, v, minimum=0, maximum=2**62),
}
def _alpha_max(path, v):
    v = _number(path, v)
    if not 0 < v < 90:
        raise _Invalid(path, f"expected a number of degrees in (0, 90), got {v!r}")
    return v


_MOTION = {
    "frames": lambda p, v: _integer(p, v, minimum=2, maximum=FRAMES_MAX),
    "to": _choice("flat", "folded"),
    "alpha_max_deg": _alpha_max,
}
_MESH = {"method": _choice("analytic", "exact")}
_TOP = {"version": None, "name": _name, "paper": None, "crease": None, "tolerance": None,
        "motion": None, "mesh": None, "trim": None}


def _table(path: str, value: Any, fields: dict, *, required: tuple[str, ...] = ()) -> dict:
    if not isinstance(value, dict):
        raise _Invalid(path, f"expected a table, got {_describe(value)}")
    for key in value:
        if key not in fields:
            close = difflib.get_close_matches(key, list(fields), n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else f"; valid keys: {', '.join(fields)}"
            raise _Invalid(f"{path}.{key}" if path else key, f"unknown key {key!r}{hint}")
    for key in required:
        if key not in value:
            raise _Invalid(f"{path}.{key}" if path else key, "missing required field")
    out = {}
    for key, check in fields.items():
        if key in value and check is not None:
            out[key] = check(f"{path}.{key}" if path else key, value[key])
    return out


def _crease_fields(path: str, raw: Any) -> dict:
    if not isinstance(raw, dict):
        raise _Invalid(path, f"expected a table, got {_describe(raw)}")
    mode = _CREASE_COMMON["mode"](f"{path}.mode", raw.get("mode", "2d"))
    if mode == "added":
        f = _table(path, raw, _ADDED, required=("on", "side"))
        if ("points" in f) == ("control_points" in f):
            raise _Invalid(f"{path}.points", "expected either points (a free-form polyline) or"
                           " control_points (6 B-spline control points), got "
                           + ("both" if "points" in f else "neither"))
        return f
    fields = {**_CREASE_COMMON, **_CREASE_MODE[mode]}
    f = _table(path, raw, fields, required=("length", *_CREASE_MODE[mode]))
    _magnitudes(path, f)
    return f


def curvature_bound(length: float, samples: int) -> float:
    """The largest |k|, |k2d| or |tau| (1/mm) a crease of ``length`` mm and ``samples``
    samples accepts: :data:`TURNS_MAX` / length, and :data:`TURN_PER_SAMPLE_MAX` radians
    per sample interval."""
    return min(TURNS_MAX / length, TURN_PER_SAMPLE_MAX * (samples - 1) / length)


def _magnitudes(path: str, f: dict) -> None:
    """Refuse sample spacings and curvatures the numerics cannot resolve, naming the field."""
    length, samples = f["length"], f.get("samples", 100)
    spacing = length / (samples - 1)
    if spacing < SPACING_MIN_MM:
        raise _Invalid(f"{path}.samples", f"expected samples spaced at least {SPACING_MIN_MM:g} mm"
                       f" apart (at most {int(length / SPACING_MIN_MM) + 1} samples on {length:g} mm),"
                       f" got {samples}")
    for key, top in (("alpha_deg", 90.0), ("beta_left_deg", 180.0), ("beta_right_deg", 180.0)):
        if key not in f:
            continue
        values = f[key]
        for i, v in enumerate(values if isinstance(values, list) else [values]):
            if not 0.0 < v < top:
                where = f"{path}.{key}" + (f"[{i}]" if isinstance(values, list) else "")
                raise _Invalid(where, f"expected degrees in (0, {top:g}) (0 < {key[:-4]} < {top:g}),"
                               f" got {v!r}")
    bound = curvature_bound(length, samples)
    for key in ("k2d", "k", "tau"):
        for i, v in enumerate(f.get(key, ())):
            if abs(v) > bound:
                raise _Invalid(f"{path}.{key}[{i}]", f"expected |{key}| <= {bound:.4g} 1/mm (at most"
                               f" {TURNS_MAX:g} / length and {TURN_PER_SAMPLE_MAX:.4g} rad per sample"
                               f" interval; beyond, the curve is not resolved), got {v!r}")


def check_frames(frames: int, samples: int, *, source: str = "<spec>", path: str = "motion.frames") -> int:
    """``frames`` if a motion of that many frames of a ``samples``-sample crease keeps the
    bounds (:data:`FRAMES_MAX`, frames x samples^2 <= :data:`FRAME_WORK_MAX`), else a SpecError."""
    if frames > FRAMES_MAX:
        raise SpecError(f"expected at most {FRAMES_MAX} frames (the bound of this field), got {frames}",
                        source=source, path=path)
    if frames * samples**2 > FRAME_WORK_MAX:
        raise SpecError(f"expected frames x samples^2 <= {FRAME_WORK_MAX:.0e} (at most"
                        f" {FRAME_WORK_MAX // samples**2} frames of {samples} samples), got {frames}",
                        source=source, path=path)
    return frames


def _build_crease(path: str, f: dict) -> Crease:
    mode = f.get("mode", "2d")
    api = {api_name(k): to_api(k, v) for k, v in f.items() if k not in ("mode", "rectify")}
    api.setdefault("samples", 100)
    api.setdefault("start", [0.0, 0.0])
    api.setdefault("heading", 0.0)
    api.setdefault("assignment", "mountain")
    # values the spline drives out of range between control values give inf or nan here;
    # the crease refuses them (GeometryError) or the exporters do (ExportError)
    makers = {"2d": Crease.from_2d, "3d": Crease.from_3d, "curves": Crease.from_curves,
              "rulings": Crease.from_ruling_angles}
    if mode == "rulings":
        api["alpha_mid"] = api.pop("alpha")
    try:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return makers[mode](**api)
    except GeometryError as err:
        name = spec_name(err.field) if err.field else err.field
        raise _Invalid(f"{path}.{name}" if name else path, err.detail) from err


def _rectified(path: str, crease: Crease, f: dict) -> Crease:
    from .rectify import Rectify

    r = f.get("rectify")
    if r is None:
        return crease
    try:
        settings = Rectify(**{api_name(k): v for k, v in r.items()})
        return crease.rectified(settings)
    except GeometryError as err:
        field = spec_name(err.field)
        raise _Invalid(f"{path}.{field}" if field.startswith("rectify") else f"{path}.rectify",
                       err.detail) from err


@dataclass(frozen=True, eq=False)
class Spec:
    """A parsed, checked spec: name, paper, creases and tolerances."""

    name: str
    paper: Paper
    creases: tuple[Crease, ...]
    tolerance: Tolerance
    source: str = "<spec>"
    motion: dict | None = None  #: frames, to, alpha_max (rad) of the [motion] table
    method: str = "analytic"    #: [mesh] method: "analytic" or "exact"
    added: tuple = ()           #: added creases (crease[1], ...), :class:`~curvedfold.multicrease.AddedCrease`
    trims: tuple = ()           #: [[trim]] curves, :class:`~curvedfold.multicrease.Trim`
    _sheet: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def model(self, *, progress: Callable | None = None) -> FoldModel | Sheet:
        """The :class:`~curvedfold.model.FoldModel` this spec describes, or a
        :class:`~curvedfold.multicrease.Sheet` when it has added creases or trims.

        Reading a spec builds nothing; a sheet is built here, once per spec (a later call
        returns the same sheet): its added creases' optimisations run now, calling
        ``progress(crease_index, evaluations, max_evaluations)`` now and then, and an added
        crease or trim that cannot be built is a :class:`SpecError` naming its field.
        """
        from .model import FoldModel

        model = FoldModel(self.paper, self.creases, name=self.name, tolerance=self.tolerance,
                          method=self.method)
        if not self.added and not self.trims:
            return model
        if "built" not in self._sheet:
            from .multicrease import Sheet

            sheet = Sheet(model, self.added, self.trims)
            try:
                sheet.build(progress=progress)
            except GeometryError as err:
                raise SpecError(err.detail, source=self.source, path=err.field or "crease") from err
            self._sheet["built"] = sheet
        return self._sheet["built"]

    def fold_motion(self, *, progress: Callable | None = None, **overrides):
        """The :class:`~curvedfold.motion.FoldMotion` of the [motion] table (or defaults),
        with keyword overrides ``frames``, ``to``, ``alpha_max``; ``progress`` as in
        :meth:`model`."""
        settings = {"frames": 20, "to": "flat", "alpha_max": math.radians(89.0)}
        settings.update(self.motion or {})
        settings.update({k: v for k, v in overrides.items() if v is not None})
        samples = max(c.samples for c in self.creases)
        check_frames(settings["frames"], samples, source=self.source,
                     path="frames" if overrides.get("frames") is not None else "motion.frames")
        model = self.model(progress=progress)
        try:
            return model.motion(**settings)
        except GeometryError as err:
            if err.field not in ("frames", "to", "alpha_max"):
                raise
            raise SpecError(err.detail, source=self.source,
                            path=f"motion.{spec_name(err.field, within='motion')}") from err


def _too_deep(data: Any, limit: int = MAX_DEPTH) -> bool:
    """Whether tables and lists nest deeper than ``limit`` (walked without recursion)."""
    stack = [(data, 1)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict):
            children = node.values()
        elif isinstance(node, (list, tuple)):
            children = node
        else:
            continue
        if depth > limit:
            return True
        stack.extend((c, depth + 1) for c in children if isinstance(c, (dict, list, tuple)))
    return False


def spec_from_dict(data: Any, *, source: str = "<spec>") -> Spec:
    """Check a spec mapping (as parsed from TOML or JSON) and build its objects."""
    if _too_deep(data):
        raise SpecError(f"expected tables and lists nested at most {MAX_DEPTH} deep", source=source)
    try:
        return _spec(data, source)
    except _Invalid as err:
        raise SpecError(err.message, source=source, path=err.path) from None


_ROTATIONAL = {
    "segments": lambda p, v: _integer(p, v, minimum=3, maximum=SEGMENTS_MAX),
    "radius": _length,
    "inner_radius": _length,
    "boundary_k2d": _number,
    "samples": lambda p, v: _integer(p, v, minimum=20, maximum=ROTATIONAL_SAMPLES_MAX),
    "frames": lambda p, v: _integer(p, v, minimum=2, maximum=ROTATIONAL_FRAMES_MAX),
    "gap_bound_mm": _mm,
    "k2d": _numbers,
    "keyframe": None,
}
_KEYFRAME = {
    "frame": lambda p, v: _integer(p, v, minimum=0, maximum=ROTATIONAL_FRAMES_MAX),
    "alpha_deg": _numbers,
    "tau": _numbers,
    "pose": lambda p, v: _numbers(p, v, min_len=4, maximum=LENGTH_MAX_MM),
}


@dataclass(frozen=True, eq=False)
class RotationalSpec:
    """A parsed rotational design (a ``[rotational]`` table): see
    :mod:`curvedfold.rotational` and ``curvedfold rotational``."""

    name: str
    design: RotationalDesign
    source: str = "<spec>"

    def model(self):
        raise SpecError("a rotational design: use `curvedfold rotational` (or"
                        " curvedfold.rotational in Python)", source=self.source, path="rotational")


def _rotational_spec(data: Any, source: str) -> RotationalSpec:
    from .rotational import RotationalDesign, State

    top = _table("", data, {"version": None, "name": _name, "rotational": None},
                 required=("version", "rotational"))
    version = data["version"]
    if version != SPEC_VERSION or isinstance(version, bool):
        raise _Invalid("version", f"expected {SPEC_VERSION}, got {_describe(version)}")
    name = top["name"] if "name" in top else _default_name(source, "sphere")
    f = _table("rotational", data["rotational"], _ROTATIONAL, required=("segments", "k2d"))
    frames = f.get("frames", 20)
    radius = f.get("radius", 300.0)
    bound = TURNS_MAX / radius
    for key, values in (("k2d", f["k2d"]), ("boundary_k2d", [f.get("boundary_k2d", 0.0)])):
        for i, v in enumerate(values):
            if abs(v) > bound:
                where = f"rotational.{key}" + (f"[{i}]" if key == "k2d" else "")
                raise _Invalid(where, f"expected |{key}| <= {bound:.4g} 1/mm ({TURNS_MAX:g} / radius),"
                               f" got {v!r}")
    raw_keys = data["rotational"].get("keyframe", [])
    if not isinstance(raw_keys, list):
        raise _Invalid("rotational.keyframe", f"expected a list of keyframe tables, got {_describe(raw_keys)}")
    if len(raw_keys) > frames:
        raise _Invalid("rotational.keyframe", f"expected at most one keyframe per frame ({frames}),"
                       f" got {len(raw_keys)}")
    keys = []
    control = None
    for i, raw in enumerate(raw_keys):
        path = f"rotational.keyframe[{i}]"
        k = _table(path, raw, _KEYFRAME, required=("frame", "alpha_deg", "tau", "pose"))
        if not 0 <= k["frame"] < frames:
            raise _Invalid(f"{path}.frame", f"expected a frame in 0..{frames - 1} (frame {frames} is"
                           f" the flat state), got {k['frame']}")
        if len(k["pose"]) != 4:
            raise _Invalid(f"{path}.pose", f"expected 4 numbers (rotation vector rx, ry about a"
                           f" horizontal axis; x and y offset), got {len(k['pose'])}")
        if len(k["alpha_deg"]) != len(k["tau"]) or (control is not None and len(k["tau"]) != control):
            raise _Invalid(f"{path}.tau", "expected as many alpha_deg and tau values as every other"
                           f" keyframe, got {len(k['alpha_deg'])} and {len(k['tau'])}")
        control = len(k["tau"])
        for j, t in enumerate(k["tau"]):
            if abs(t) > bound:
                raise _Invalid(f"{path}.tau[{j}]", f"expected |tau| <= {bound:.4g} 1/mm ({TURNS_MAX:g} /"
                               f" radius), got {t!r}")
        keys.append((k["frame"], State(np.radians(k["alpha_deg"]), k["tau"], k["pose"])))
    if len({fr for fr, _ in keys}) != len(keys):
        raise _Invalid("rotational.keyframe", "expected each frame at most once")
    try:
        design = RotationalDesign(
            n=f["segments"], k2d=f["k2d"], radius=f.get("radius", 300.0),
            inner_radius=f.get("inner_radius", 8.0), boundary_k2d=f.get("boundary_k2d", 0.0),
            samples=f.get("samples", 100), frames=frames, keyframes=tuple(sorted(keys)),
            name=name, gap_bound=f.get("gap_bound_mm", 2.5), control_count=control or 4)
    except GeometryError as err:
        field_name = {"segments": "segments", "boundary_k2d": "boundary_k2d",
                      "inner_radius": "inner_radius", "frames": "frames"}.get(err.field, err.field)
        raise _Invalid(f"rotational.{field_name}" if field_name else "rotational", err.detail) from err
    return RotationalSpec(name=name, design=design, source=source)


def _spec(data: Any, source: str):
    if isinstance(data, dict) and "rotational" in data:
        return _rotational_spec(data, source)
    top = _table("", data, _TOP, required=("version", "paper", "crease"))
    version = data["version"]
    if version != SPEC_VERSION or isinstance(version, bool):
        raise _Invalid("version", f"expected {SPEC_VERSION}, got {_describe(version)}")
    name = top["name"] if "name" in top else _default_name(source, "model")
    paper_f = _table("paper", data["paper"], _PAPER)
    if "polygon" in paper_f:
        if "width" in paper_f or "height" in paper_f:
            raise _Invalid("paper", "expected either width and height or polygon, got both")
        try:
            paper = Paper.polygon(paper_f["polygon"])
        except GeometryError as err:
            raise _Invalid("paper.polygon", err.detail) from err
    else:
        for key in ("width", "height"):
            if key not in paper_f:
                raise _Invalid(f"paper.{key}", "missing required field (or give paper.polygon)")
        paper = Paper.rectangle(paper_f["width"], paper_f["height"])
    raw_creases = data["crease"]
    if not isinstance(raw_creases, list) or not raw_creases:
        raise _Invalid("crease", f"expected a list of crease tables ([[crease]]), got {_describe(raw_creases)}")
    if len(raw_creases) > CREASES_MAX + 1:
        raise _Invalid("crease", f"expected at most {CREASES_MAX + 1} creases (a primary and"
                       f" {CREASES_MAX} added; the bound of this field), got {len(raw_creases)}")
    creases, added_fields = [], []
    for i, c in enumerate(raw_creases):
        fields = _crease_fields(f"crease[{i}]", c)
        if fields.get("mode") == "added":
            if i == 0:
                raise _Invalid("crease[0].mode", "expected the primary crease first (mode"
                               " '2d', '3d', 'curves' or 'rulings'), got 'added'")
            added_fields.append((i, fields))
            continue
        if i > 0:
            raise _Invalid(f"crease[{i}].mode", "expected 'added' (a crease after the first lies"
                           f" on the surface of an earlier one), got {fields.get('mode', '2d')!r}")
        creases.append(_rectified(f"crease[{i}]", _build_crease(f"crease[{i}]", fields), fields))
    creases = tuple(creases)
    for i, c in enumerate(creases):
        inside = paper.contains(c.X2d)
        if inside.sum() < 2:
            raise _Invalid(f"crease[{i}]", "the crease never enters the paper (fewer than 2 of"
                           f" its {c.samples} samples lie on the sheet)")
        if np.any(np.diff(np.flatnonzero(inside)) > 1):
            raise _Invalid(f"crease[{i}]", "the crease leaves the paper and enters it again;"
                           " only one stretch of a crease may lie on the sheet")
    added = tuple(_added_crease(f"crease[{i}]", f) for i, f in added_fields)
    raw_trims = data.get("trim", [])
    if not isinstance(raw_trims, list):
        raise _Invalid("trim", f"expected a list of trim tables ([[trim]]), got {_describe(raw_trims)}")
    if len(raw_trims) > TRIMS_MAX:
        raise _Invalid("trim", f"expected at most {TRIMS_MAX} trims (the bound of this field),"
                       f" got {len(raw_trims)}")
    trims = tuple(_trim(f"trim[{k}]", t) for k, t in enumerate(raw_trims))
    tol = Tolerance(**_table("tolerance", data.get("tolerance", {}), _TOLERANCE))
    motion = None
    if "motion" in data:
        m = _table("motion", data["motion"], _MOTION)
        motion = {"frames": m.get("frames", 20), "to": m.get("to", "flat"),
                  "alpha_max": math.radians(m.get("alpha_max_deg", 89.0))}
        try:
            check_frames(motion["frames"], max(c.samples for c in creases))
        except SpecError as err:
            raise _Invalid(err.path, err.detail) from None
        if motion["to"] == "folded":
            top = max(float(np.max(c.alpha)) for c in creases)
            if motion["alpha_max"] <= top:
                raise _Invalid("motion.alpha_max_deg", "expected more than the design's largest"
                               f" folding angle ({math.degrees(top):.4g} degrees), got"
                               f" {math.degrees(motion['alpha_max']):.6g}")
    method = _table("mesh", data.get("mesh", {}), _MESH).get("method", "analytic")
    spec = Spec(name=name, paper=paper, creases=creases, tolerance=tol, source=source,
                motion=motion, method=method, added=added, trims=trims)
    return spec


def _added_crease(path: str, f: dict):
    from .multicrease import AddedCrease, fit_bspline

    try:
        control = (np.array(f["control_points"], dtype=float) if "control_points" in f
                   else fit_bspline(f["points"]))
    except GeometryError as err:
        raise _Invalid(f"{path}.points", err.detail) from err
    opt = f.get("optimize")
    if opt is not None:
        opt = dict(opt)
        if "step_mm" in opt:
            opt["step"] = opt.pop("step_mm")
    return AddedCrease(on=f["on"], side=f["side"], control_points=control,
                       assignment=f.get("assignment"), optimize=opt)


def _trim(path: str, raw):
    from .multicrease import Trim

    f = _table(path, raw, _TRIM, required=("points",))
    return Trim(np.array(f["points"], dtype=float))


def read_spec(path: str | Path) -> Spec:
    """Read and check a ``.toml`` or ``.json`` spec file."""
    data, source = read_spec_data(path)
    return spec_from_dict(data, source=source)


def read_spec_data(path: str | Path) -> tuple[Any, str]:
    """The parsed but unchecked contents of a spec file, and its name for messages."""
    path = Path(path)
    source = str(path)
    raw = read_bytes(path, limit=MAX_SPEC_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise SpecError(f"expected UTF-8 text, got a byte {raw[err.start]:#04x} at offset {err.start}",
                        source=source) from None
    suffix = path.suffix.lower()
    try:
        if suffix == ".json":
            data = json.loads(text)
        elif suffix == ".toml":
            data = tomllib.loads(text)
        else:
            raise SpecError(f"expected a .toml or .json file, got {suffix or 'no extension'!r}",
                            source=source)
    except json.JSONDecodeError as err:
        raise SpecError(f"invalid JSON: {err.msg} (line {err.lineno}, column {err.colno})",
                        source=source) from None
    except tomllib.TOMLDecodeError as err:
        raise SpecError(f"invalid TOML: {err}", source=source) from None
    except RecursionError:
        raise SpecError(f"expected tables and lists nested at most {MAX_DEPTH} deep, got far"
                        " deeper nesting", source=source) from None
    except ValueError as err:  # e.g. an integer of more than 4300 digits
        raise SpecError(f"invalid {suffix[1:].upper()}: {str(err).splitlines()[0][:200]}",
                        source=source) from None
    return data, source


def load_spec(path: str | Path):
    """The :class:`~curvedfold.model.FoldModel` of a spec file (see :func:`read_spec`)."""
    return read_spec(path).model()
