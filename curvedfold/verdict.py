"""The one verdict of a design, used by ``check``, ``batch`` and ``sweep`` alike.

A design passes when its report keeps every tolerance with self-collisions counted, and,
when its spec has a ``[motion]`` table, every frame of that motion does too (tolerances,
crossings, collisions). :func:`judge` computes that once; :func:`summary_row` turns a
verdict (or the error that prevented one) into the summary row of ``batch`` and ``sweep``,
so "invalid" (bad input, exit 2) and "error" (cannot be built, exit 1) mean the same
everywhere, and :func:`exit_status` is the one mapping of rows to an exit code.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

from .errors import CurvedFoldError, OutputError, SpecError

__all__ = ["Verdict", "judge", "judge_model", "frame_failures", "summary_row", "error_status",
           "exit_status", "SUMMARY_FIELDS"]

#: columns of the batch and sweep summary
SUMMARY_FIELDS = ("design", "status", "ok", "angle_sum_max", "flatness_max", "isometry_max",
                  "crossings", "collisions", "seconds", "error", "spec")


@dataclass(frozen=True, eq=False)
class Verdict:
    """A design's report (collisions counted), every reason it fails, and its motion's
    failing frames ``(frame, reason)`` when the spec has a ``[motion]`` table."""

    report: object
    failures: tuple[str, ...]
    motion: object | None = None
    bad_frames: tuple[tuple[int, str], ...] = ()

    @property
    def ok(self) -> bool:
        return not self.failures

    @property
    def name(self) -> str:
        return self.report.name


def frame_failures(motion, progress: Callable[[int], None] | None = None) -> list[tuple[int, str]]:
    """``(frame, reason)`` of every frame of ``motion`` that breaks a tolerance or collides;
    ``progress(frame)`` is called as each frame's collisions are counted."""
    bad = []
    for f, r in enumerate(motion.reports()):
        reasons = list(r.failures)
        hits = len(motion.collisions_of(f))
        if progress:
            progress(f)
        if hits:
            reasons.append(f"{hits} pairs of faces pass through each other")
        if reasons:
            bad.append((f, f"frame {f} (t = {float(motion.t[f]):.3g}): " + "; ".join(reasons)))
    return bad


def _frames_message(bad) -> str:
    frames = [f for f, _ in bad]
    shown = ", ".join(str(f) for f in frames[:10]) + (" ..." if len(frames) > 10 else "")
    return f"motion frames {shown} break a tolerance or collide (first: {bad[0][1]})"


def judge_model(model, *, motion=None, progress=None) -> Verdict:
    """The verdict of a built ``model`` (a FoldModel or a Sheet) and of its ``motion``."""
    report = model.report(collisions=True)
    failures = list(report.failures)
    bad = frame_failures(motion, progress) if motion is not None else []
    if bad:
        failures.append(_frames_message(bad))
    return Verdict(report=report, failures=tuple(failures), motion=motion, bad_frames=tuple(bad))


def judge(spec, *, progress=None) -> Verdict:
    """The verdict of a parsed spec: its model, and its ``[motion]`` table's motion if any."""
    model = spec.model()
    motion = spec.fold_motion() if spec.motion is not None else None
    return judge_model(model, motion=motion, progress=progress)


def judge_report(report) -> Verdict:
    """The verdict of a report that already counts collisions (a sweep through the batch axis)."""
    return Verdict(report=report, failures=tuple(report.failures))


def error_status(err: BaseException) -> str:
    """"invalid" for bad input (a spec error, an output that cannot be written), "error"
    for a design that cannot be built."""
    return "invalid" if isinstance(err, (SpecError, OutputError)) else "error"


def summary_row(design: str, result: Verdict | CurvedFoldError, *, source: str = "",
                seconds: float = 0.0, skipped: bool = False) -> dict:
    """The summary row of one design: its verdict's figures, or the error that stopped it.

    ``status``: built (passes), failed (a tolerance, a collision or a motion frame broke),
    skipped (passes; its outputs were up to date and not written again), error (cannot
    be built) or invalid (bad spec). A skipped design that fails is "failed": the verdict
    is recorded whether or not its files are rewritten.
    """
    row = dict.fromkeys(SUMMARY_FIELDS)
    row.update(design=design, seconds=seconds, spec=source, error="")
    if isinstance(result, Verdict):
        r = result.report
        row.update(ok=result.ok, angle_sum_max=r.angle_sum_max, flatness_max=r.flatness_max,
                   isometry_max=r.isometry_max, crossings=r.crossings, collisions=r.collisions,
                   error="; ".join(result.failures))
        row["status"] = ("skipped" if skipped else "built") if result.ok else "failed"
    else:
        row["status"] = error_status(result)
        message = str(result)
        row["error"] = message if isinstance(result, SpecError) or message.startswith(source) \
            else f"{source}: {message}"
    return row


def exit_status(rows) -> int:
    """2 when a spec is invalid, else 1 when a design fails or cannot be built, else 0."""
    if any(r["status"] == "invalid" for r in rows):
        return 2
    if any(r["status"] == "error" or r["ok"] is False for r in rows):
        return 1
    return 0


def renamed(obj, name: str):
    """A copy of a Spec or a report under another name."""
    return replace(obj, name=name)
