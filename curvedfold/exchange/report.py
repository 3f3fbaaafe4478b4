"""Developability report as JSON (the same numbers as the text table)."""

from __future__ import annotations

import json


def to_bytes(model) -> bytes:
    report = model.report() if hasattr(model, "report") else model
    return (json.dumps(report.to_dict(), indent=2, allow_nan=False) + "\n").encode()
