"""Reports as JSON (the same numbers as the text table); a motion's per-frame table
as JSON or CSV."""

from __future__ import annotations

import csv
import io
import json


def _is_motion(obj) -> bool:
    return hasattr(obj, "meshes") and hasattr(obj, "frames")


def to_bytes(model) -> bytes:
    if _is_motion(model):
        data = model.summary()
    else:
        report = model.report() if hasattr(model, "report") else model
        data = report.to_dict()
    return (json.dumps(data, indent=2, allow_nan=False) + "\n").encode()


def csv_bytes(motion) -> bytes:
    """One row per frame of a motion: the figures of its report."""
    rows = motion.frame_rows()
    out = io.StringIO()
    fields = [k for k, v in rows[0].items() if not isinstance(v, (list, dict))]
    writer = csv.DictWriter(out, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue().encode()
