"""Batch generation and parameter sweeps on any concurrent.futures-style executor.

:func:`run` builds many specs; each job reads its spec, builds the model,
writes the chosen outputs atomically and returns one summary row, so a
failing or invalid spec never stops the others. Jobs go to ``executor.submit``
(a ``ProcessPoolExecutor``, a ``dask.distributed.Client``, or anything with the
same ``submit`` / ``result`` protocol); without one they run in this process.
A design whose outputs all exist and are newer than its spec is skipped
(its row is still computed, nothing is written) unless ``overwrite``.

:func:`sweep_grid` expands ``--set PATH=start:stop:step`` (or ``a,b,c``) over a
spec into one design per combination; :func:`sweep_reports` computes the
reports of a sweep over one crease's control values through the leading
batch axis, in chunks, instead of one model at a time.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from .errors import CurvedFoldError, SpecError

__all__ = ["Row", "run", "build_job", "parse_set", "sweep_grid", "sweep_reports", "SUMMARY_FIELDS"]

from .verdict import SUMMARY_FIELDS, judge, renamed as _renamed, summary_row

#: output name -> file suffix (as `curvedfold build`)
OUTPUTS = {"obj": ".obj", "glb": ".glb", "svg": ".svg", "fold": ".fold", "json": ".report.json"}


@dataclass
class Row:
    """One design's line in the summary. ``status``: built, skipped, failed (a
    tolerance broke), error (could not be built) or invalid (bad spec)."""

    design: str
    status: str
    ok: bool | None = None
    angle_sum_max: float | None = None
    flatness_max: float | None = None
    isometry_max: float | None = None
    crossings: int | None = None
    collisions: int | None = None
    seconds: float = 0.0
    error: str = ""
    spec: str = ""

    def as_dict(self) -> dict:
        return {f: getattr(self, f) for f in SUMMARY_FIELDS}


def _targets(out_dir: Path, name: str, formats: Sequence[str]) -> list[Path]:
    from .exchange import output_path

    return [output_path(out_dir, name, OUTPUTS[f]) for f in formats]


def build_job(spec: str | dict, out_dir: str | None, formats: Sequence[str] = (),
              overwrite: bool = False, name: str | None = None) -> dict:
    """Build one design, judge it (:func:`curvedfold.verdict.judge`, the verdict of
    ``check``) and write its outputs; returns its summary row as a dict.

    ``spec`` is a path or an already parsed spec mapping (then ``name`` names
    it). Never raises for a bad design: the row says what went wrong. A design whose
    outputs are up to date is not written again, but is judged all the same.
    """
    from .exchange import up_to_date, write_outputs
    from .spec import check_name, read_spec, spec_from_dict

    t0 = time.perf_counter()
    source = spec if isinstance(spec, str) else f"<{name}>"
    design = name or Path(source).name.split(".")[0]
    fresh = False
    try:
        if name:
            check_name(name, source=source)
        parsed = read_spec(spec) if isinstance(spec, str) else spec_from_dict(spec, source=source)
        if name:
            parsed = _renamed(parsed, name)
        design = parsed.name
        result = judge(parsed)
        targets = _targets(Path(out_dir), parsed.name, formats) if out_dir else []
        fresh = bool(targets) and not overwrite and isinstance(spec, str) and up_to_date(targets, spec)
        if targets and not fresh:
            write_outputs(parsed.model(), targets)
    except CurvedFoldError as err:
        result = err
    return summary_row(design, result, source=source, seconds=time.perf_counter() - t0, skipped=fresh)


def _chunk_job(jobs: list[tuple]) -> list[dict]:
    return [build_job(*job) for job in jobs]


def run(specs: Iterable, out_dir: str | Path | None, *, formats: Sequence[str] = tuple(OUTPUTS),
        executor=None, overwrite: bool = False, chunk: int = 8,
        progress: Callable[[int], None] | None = None) -> list[Row]:
    """Build every spec (paths, or ``(name, mapping)`` pairs); rows in input order.

    ``executor``: anything with ``submit(fn, *args)`` returning futures with
    ``result()`` (concurrent.futures executors, a dask ``Client``). Jobs are
    sent in chunks of ``chunk`` designs; ``progress(n)`` is called as n more finish.
    """
    from .exchange import remove_partial_files

    from .exchange import make_folder

    if out_dir is not None:
        make_folder(out_dir)
        remove_partial_files(out_dir)
    jobs = []
    for s in specs:
        if isinstance(s, tuple):
            jobs.append((s[1], str(out_dir) if out_dir else None, tuple(formats), overwrite, s[0]))
        else:
            jobs.append((str(s), str(out_dir) if out_dir else None, tuple(formats), overwrite, None))
    chunks = [jobs[i : i + chunk] for i in range(0, len(jobs), max(1, chunk))]
    results: list[list[dict]] = [None] * len(chunks)  # type: ignore[list-item]
    if executor is None:
        for i, c in enumerate(chunks):
            results[i] = _chunk_job(c)
            if progress:
                progress(len(c))
    else:
        futures = [executor.submit(_chunk_job, c) for c in chunks]
        pending = dict(enumerate(futures))
        while pending:
            for i in list(pending):
                f = pending[i]
                if f.done():
                    results[i] = f.result()
                    del pending[i]
                    if progress:
                        progress(len(chunks[i]))
            if pending:
                time.sleep(0.002)
    return [Row(**r) for chunk_rows in results for r in chunk_rows]


# -- sweeps -------------------------------------------------------------------------------

_PATH = re.compile(r"^[A-Za-z_][A-Za-z_0-9]*(\[\d+\])?(\.[A-Za-z_][A-Za-z_0-9]*(\[\d+\])?)*$")


def parse_set(text: str) -> tuple[str, list[float]]:
    """``"crease[0].alpha_deg[1]=10:80:5"`` or ``"...=10,20,40"`` -> (path, values).

    Errors are SpecErrors whose source is ``--set`` (the option, not the spec file)."""
    from .spec import SWEEP_MAX

    if "=" not in text:
        raise SpecError(f"expected PATH=start:stop:step or PATH=a,b,c, got {text!r}", source="--set")
    path, _, values = text.partition("=")
    path = path.strip()
    if not _PATH.match(path):
        raise SpecError(f"expected a field path such as crease[0].alpha_deg[1], got {path!r}",
                        source="--set")
    bad = SpecError(f"expected start:stop:step with a step towards stop, or a list of numbers,"
                    f" got {values!r}", source="--set", path=path)
    try:
        if ":" in values:
            parts = [float(v) for v in values.split(":")]
            if len(parts) != 3 or parts[2] == 0 or (parts[1] - parts[0]) / parts[2] < 0:
                raise bad
            steps = (parts[1] - parts[0]) / parts[2] + 1e-9
            if not math.isfinite(steps) or steps >= SWEEP_MAX:
                raise SpecError(f"expected at most {SWEEP_MAX} values (the bound of a sweep), got"
                                f" {steps:.3g} steps", source="--set", path=path)
            count = int(math.floor(steps)) + 1
            grid = [parts[0] + k * parts[2] for k in range(count)]
        else:
            grid = [float(v) for v in values.split(",") if v.strip()]
    except SpecError:
        raise
    except ValueError:  # a value that is no number
        raise bad from None
    if not grid:
        raise SpecError("expected at least one value", source="--set", path=path)
    if len(grid) > SWEEP_MAX:
        raise SpecError(f"expected at most {SWEEP_MAX} values (the bound of a sweep), got {len(grid)}",
                        source="--set", path=path)
    return path, [float(np.round(v, 12)) for v in grid]


def _steps(path: str) -> list[str | int]:
    out: list[str | int] = []
    for part in path.split("."):
        m = re.match(r"^([A-Za-z_][A-Za-z_0-9]*)(?:\[(\d+)\])?$", part)
        out.append(m.group(1))
        if m.group(2) is not None:
            out.append(int(m.group(2)))
    return out


def set_path(data: Any, path: str, value: float) -> None:
    """Set the numeric field at ``path`` of a spec mapping, which must exist."""
    steps = _steps(path)
    node = data
    for step in steps[:-1]:
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            raise SpecError("no such field in the spec", path=path) from None
    last = steps[-1]
    try:
        old = node[last]
    except (KeyError, IndexError, TypeError):
        raise SpecError("no such field in the spec", path=path) from None
    if isinstance(old, bool) or not isinstance(old, (int, float)):
        raise SpecError(f"expected a numeric field to sweep, got {type(old).__name__}", path=path)
    node[last] = value


def _label(path: str, value: float) -> str:
    short = re.sub(r"^crease\[(\d+)\]\.", r"c\1.", path)
    short = re.sub(r"[^A-Za-z0-9]+", "", short.replace(".", "_").replace("[", "")) or "p"
    return f"{short}={value:g}"


def sweep_grid(data: dict, sets: Sequence[tuple[str, list[float]]], *, base: str,
               source: str = "<spec>") -> list[tuple[str, dict, dict]]:
    """One ``(name, spec mapping, values)`` per combination of the swept values; a --set path
    that the spec ``source`` does not have is a SpecError naming that file."""
    from .spec import SWEEP_MAX, check_name

    total = math.prod(len(v) for _, v in sets)
    if total > SWEEP_MAX:
        raise SpecError(f"expected at most {SWEEP_MAX} designs in a sweep (the bound), got"
                        f" {' x '.join(str(len(v)) for _, v in sets)} = {total}", source="--set")
    out = []
    paths = [p for p, _ in sets]
    for combo in itertools.product(*[v for _, v in sets]):
        d = copy.deepcopy(data)
        for p, v in zip(paths, combo):
            try:
                set_path(d, p, v)
            except SpecError as err:
                raise SpecError(f"{err.detail} (--set {p})", source=source, path=p) from None
        name = "__".join([base] + [_label(p, v) for p, v in zip(paths, combo)])
        check_name(name, source="--set", path="name")  # the swept design's name, made of base and the values
        d["name"] = name
        out.append((name, d, dict(zip(paths, combo))))
    return out


_CONTROL = re.compile(r"^crease\[0\]\.(k2d|k|tau|alpha_deg|beta_left_deg|beta_right_deg)\[(\d+)\]$")


def batchable(sets: Sequence[tuple[str, list[float]]]) -> bool:
    """Whether every swept field is a control value of crease[0] (the batch axis can take it)."""
    return all(_CONTROL.match(p) for p, _ in sets)


def _one_report(data: dict, name: str):
    """The report of one design of a sweep, or the library error that says why it has none."""
    from .spec import spec_from_dict

    try:
        return spec_from_dict(data, source=f"<{name}>").model().report(collisions=True)
    except CurvedFoldError as err:
        return err


def sweep_reports(data: dict, grid: Sequence[tuple[str, dict, dict]], *, chunk: int = 256,
                  source: str = "<spec>", progress: Callable[[int], None] | None = None):
    """Reports of a sweep over crease[0]'s control values, through the batch axis.

    Returns one report, self-collisions counted (or the SpecError / CurvedFoldError
    of that design) per grid entry. A chunk in which some design is invalid falls back to one model
    at a time, so every design gets its own report or error.
    """
    from dataclasses import replace

    from .collision import self_intersections
    from .spec import api_name, spec_from_dict, to_api

    base = spec_from_dict(data, source=source)
    crease = base.creases[0]
    out: list = []
    for start in range(0, len(grid), chunk):
        part = grid[start : start + chunk]
        controls = {k: np.repeat(np.asarray(v)[None], len(part), axis=0)
                    for k, v in crease.controls.items()}
        for i, (_, _, values) in enumerate(part):
            for path, value in values.items():
                field, idx = _CONTROL.match(path).groups()
                key = api_name(field)
                if key not in controls:
                    raise SpecError(f"mode {crease.mode!r} has no {field}", path=path)
                if int(idx) >= controls[key].shape[-1]:
                    raise SpecError("no such control value", path=path)
                controls[key][i, int(idx)] = to_api(field, value)
        reports = None
        if not (base.added or base.trims):  # a whole sheet is built one design at a time
            try:
                batch = base.model().replace(creases=(crease.replace(controls=controls),))
                # self-collisions member by member, so that the verdict is check's
                reports = [replace(r, name=name, collisions=int(len(self_intersections(batch.mesh(i)))))
                           for i, (r, (name, _, _)) in enumerate(zip(batch.reports(), part))]
            except CurvedFoldError:
                reports = None  # some design of the chunk is invalid: one at a time
        if reports is None:
            reports = [_one_report(d, name) for name, d, _ in part]
        out.extend(reports)
        if progress:
            progress(len(part))
    return out
