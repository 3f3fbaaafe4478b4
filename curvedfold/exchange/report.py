"""Reports as JSON (the same numbers as the text table); a motion's per-frame table
as JSON or CSV."""

from __future__ import annotations

import csv
import io
import json

from ..developability import DevelopabilityReport
from ._common import is_motion


def to_bytes(model) -> bytes:
    """A motion's summary, or a model's (or a report's own) report, as JSON."""
    if is_motion(model):
        data = model.summary()
    else:
        report = model if isinstance(model, DevelopabilityReport) else model.report()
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


def summary_bytes(rows, fmt: str) -> bytes:
    """A batch or sweep summary (dicts with the same keys) as ``"json"`` or ``"csv"``."""
    rows = [dict(r) for r in rows]
    if fmt == "json":
        clean = [{k: (None if isinstance(v, float) and v != v else v) for k, v in r.items()} for r in rows]
        return (json.dumps(clean, indent=2, allow_nan=False) + "\n").encode()
    out = io.StringIO()
    fields = list(rows[0]) if rows else []
    writer = csv.DictWriter(out, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue().encode()


def junit_bytes(cases) -> bytes:
    """JUnit XML: one test case per design; ``cases`` are dicts with name, file, seconds,
    and failure or error messages (empty when the design passed)."""
    from xml.etree import ElementTree as ET

    suite = ET.Element("testsuite", name="curvedfold check", tests=str(len(cases)),
                       failures=str(sum(1 for c in cases if c.get("failure"))),
                       errors=str(sum(1 for c in cases if c.get("error"))),
                       time=f"{sum(c.get('seconds', 0.0) for c in cases):.6f}")
    for c in cases:
        case = ET.SubElement(suite, "testcase", classname="curvedfold.check", name=c["name"],
                             file=c.get("file", ""), time=f"{c.get('seconds', 0.0):.6f}")
        if c.get("failure"):
            el = ET.SubElement(case, "failure", message=c["failure"].splitlines()[0][:500],
                               type="tolerance")
            el.text = c["failure"]
        if c.get("error"):
            el = ET.SubElement(case, "error", message=c["error"][:500], type="invalid")
            el.text = c["error"]
    ET.indent(suite)
    return ET.tostring(suite, encoding="utf-8", xml_declaration=True) + b"\n"
