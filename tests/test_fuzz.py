"""Fuzzed specs (issue 15): a seeded generator of mutated and random specs.

Every field of a few base specs is deleted, given the wrong type, 0, negative, tiny, huge,
nan/inf, a huge list, unicode and control characters or deep nesting, and random junk
specs are made from scratch. For each case: only the library's own errors escape
(:class:`curvedfold.errors.CurvedFoldError`), no numpy warning is printed, every model that
builds exports every format without NaN or infinity and parses back, and a failed export
leaves nothing behind. The everyday tier runs a few hundred cases; ``-m slow`` thousands.
"""

from __future__ import annotations

import copy
import json
import math
import random
import struct
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from curvedfold.errors import CurvedFoldError
from curvedfold.exchange import export
from curvedfold.spec import RotationalSpec, spec_from_dict

CREASE = {"mode": "2d", "samples": 24, "length": 260.0, "start": [-14.0, 17.0], "heading_deg": 50.0,
          "k2d": [0.00625, 0.00714, 0.00667, 0.00625], "alpha_deg": [30.0, 32.0, 34.0, 36.0],
          "tau": [0.0, 0.001, 0.0, -0.001], "assignment": "mountain"}
PAPER = {"width": 200.0, "height": 200.0}
TOL = {"angle_rad": 8.7e-4, "flatness_mm": 0.1, "isometry_mm": 0.1}

BASES = [
    {"version": 1, "name": "two-d", "paper": PAPER, "crease": [CREASE], "tolerance": TOL},
    {"version": 1, "name": "three-d", "paper": {"polygon": [[0, 0], [200, 0], [220, 120], [100, 210], [0, 180]]},
     "crease": [{**{k: v for k, v in CREASE.items() if k not in ("k2d",)}, "mode": "3d",
                 "k": [0.0075, 0.008, 0.0085, 0.008]}],
     "motion": {"frames": 3, "to": "flat"}},
    {"version": 1, "name": "curves", "paper": PAPER,
     "crease": [{**{k: v for k, v in CREASE.items() if k != "alpha_deg"}, "mode": "curves",
                 "k": [0.0075, 0.008, 0.0085, 0.008]}], "mesh": {"method": "exact"}},
    {"version": 1, "name": "rulings", "paper": PAPER,
     "crease": [{**{k: v for k, v in CREASE.items() if k not in ("alpha_deg", "tau")}, "mode": "rulings",
                 "beta_left_deg": [96.0, 93.0, 88.0, 84.0], "beta_right_deg": [82.0, 86.0, 91.0, 95.0],
                 "alpha_deg": 33.0, "rectify": {"alpha": True}}]},
    {"version": 1, "name": "added", "paper": PAPER,
     "crease": [CREASE, {"mode": "added", "on": 0, "side": "right", "assignment": "valley",
                         "control_points": [[53.179, -2.972], [61.716, 2.355], [80.826, 9.811],
                                            [111.546, 9.624], [130.681, 2.484], [139.442, -2.47]]}]},
    {"version": 1, "name": "sphere", "rotational": {"segments": 6, "k2d": [0.004, 0.005, 0.006, 0.005],
                                                    "samples": 30, "frames": 4}},
]

#: the values a mutated field can take
HUGE_LIST = [1.0] * 5000
DEEP: list = [1.0]
for _ in range(40):
    DEEP = [DEEP]


def _values(rng: random.Random):
    return [None, "x", "", True, [], {}, 0, 0.0, -1, -1e-3, 1e-300, 5e-324, 1e300, 2**63, 10**400,
            math.nan, math.inf, -math.inf, HUGE_LIST, [[1.0, 2.0]] * 3000, "\x00\x1b[2J\u202e\U0001F600",
            "../../x", "é" * 300, DEEP,
            {"nested": {"deeper": [1, {"x": 2}]}}, rng.uniform(-1e3, 1e3), rng.randint(-5, 5),
            [rng.uniform(-1, 1) for _ in range(rng.randint(0, 7))]]


def _paths(node, prefix=()):
    """Every (path) into a spec: tables' keys and lists' indices."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list) and len(node) < 50:
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _mutate(spec, rng: random.Random):
    spec = copy.deepcopy(spec)
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        paths = [p for p in _paths(spec) if p]
        path = rng.choice(paths)
        parent = spec
        for step in path[:-1]:
            parent = parent[step]
        last = path[-1]
        action = rng.random()
        if action < 0.15:
            del parent[last]
        elif action < 0.2 and isinstance(parent, dict):
            parent[rng.choice(("unknown", "namee", "\x00", "é"))] = 1.0
        elif action < 0.3 and isinstance(parent[last], (int, float)) and not isinstance(parent[last], bool):
            parent[last] = parent[last] * rng.choice((-1, 10, 1000, 1e-6, 0.5, 1.5))
        else:
            parent[last] = rng.choice(_values(rng))
    return spec


def _nudge(spec, rng: random.Random):
    """Small changes of a few numbers: mostly still valid, so that models get built."""
    spec = copy.deepcopy(spec)
    numeric = [p for p in _paths(spec) if p and isinstance(_at(spec, p), float)]
    for path in rng.sample(numeric, min(len(numeric), rng.randint(1, 4))):
        parent = _at(spec, path[:-1])
        parent[path[-1]] = parent[path[-1]] * rng.uniform(0.8, 1.2)
    return spec


def _at(node, path):
    for step in path:
        node = node[step]
    return node


def _junk(rng: random.Random, depth=0):
    kind = rng.random()
    if depth > 3 or kind < 0.4:
        return rng.choice(_values(rng)[:-3])
    if kind < 0.7:
        return [_junk(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    keys = ["version", "name", "paper", "crease", "tolerance", "motion", "mesh", "trim", "rotational",
            "width", "polygon", "mode", "samples", "k2d"]
    return {rng.choice(keys): _junk(rng, depth + 1) for _ in range(rng.randint(0, 5))}


def cases(n: int, seed: int):
    rng = random.Random(seed)
    for i in range(n):
        if i % 10 == 9:
            top = _junk(rng)
            if isinstance(top, dict) and rng.random() < 0.7:
                top["version"] = 1
            yield f"junk {i}", top
        elif i % 10 in (3, 6):
            yield f"nudged {i}", _nudge(rng.choice(BASES), rng)
        else:
            yield f"mutant {i}", _mutate(rng.choice(BASES), rng)


def _no_nan_json(data: bytes):
    def bad(token):
        raise AssertionError(f"non-finite {token} in JSON output")
    return json.loads(data, parse_constant=bad)


def _glb_json(data: bytes):
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data)
    size, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    return _no_nan_json(data[20:20 + size])


def _check_outputs(folder, name):
    obj = (folder / f"{name}.obj").read_text()
    assert "nan" not in obj.lower() and "inf" not in obj.lower().replace("info", "")
    assert "\nf " in obj
    gltf = _glb_json((folder / f"{name}.glb").read_bytes())
    assert gltf["meshes"]
    ET.fromstring((folder / f"{name}.svg").read_bytes())
    fold = _no_nan_json((folder / f"{name}.fold").read_bytes())
    assert np.all(np.isfinite(np.array(fold["vertices_coords"], dtype=float)))
    _no_nan_json((folder / f"{name}.json").read_bytes())


def run_case(label, data, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy warning would be text before the CLI's line
        try:
            spec = spec_from_dict(data, source="<fuzz>")
        except CurvedFoldError:
            return "refused"
        if isinstance(spec, RotationalSpec):
            return "rotational"
        try:
            model = spec.model()
            model.report()
        except CurvedFoldError:
            return "cannot be built"
        folder = tmp_path / label.replace(" ", "-")
        folder.mkdir()
        written = []
        for suffix in (".obj", ".glb", ".svg", ".fold", ".json"):
            try:
                written.append(export(model, folder / f"{model.name}{suffix}"))
            except CurvedFoldError:
                assert sorted(p.name for p in folder.iterdir()) == sorted(p.name for p in written), \
                    f"{label}: a failed export left something behind"
                return "export refused"
        _check_outputs(folder, model.name)
        return "built"


def _run(n, seed, tmp_path):
    outcomes: dict[str, int] = {}
    for label, data in cases(n, seed):
        try:
            outcome = run_case(label, data, tmp_path)
        except CurvedFoldError as err:  # pragma: no cover - run_case catches these
            outcome = f"library error {type(err).__name__}"
        except Exception as err:
            raise AssertionError(f"{label} (seed {seed}): {type(err).__name__}: {err}\n"
                                 f"{json.dumps(data, default=str)[:2000]}") from err
        outcomes[outcome] = outcomes.get(outcome, 0) + 1
    return outcomes


def test_fuzzed_specs_everyday(tmp_path):
    outcomes = _run(300, seed=15, tmp_path=tmp_path)
    assert sum(outcomes.values()) == 300
    assert outcomes.get("refused", 0) > 100 and outcomes.get("built", 0) >= 30, outcomes


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_fuzzed_specs_many(tmp_path, seed):
    outcomes = _run(400, seed=1000 + seed, tmp_path=tmp_path)
    assert sum(outcomes.values()) == 400 and outcomes.get("refused", 0) > 100, outcomes
