"""The real client: the bundled examples, in FOLD and in SVG (CASES says which, and why the rest
are left out), imported into Origami Simulator through its own file input and folded in headless
Chromium (tests/browser/origami_simulator.py).

Checked per file: the simulator's vertex, edge and face counts equal the file's (nothing merged,
nothing dropped: the files are triangulated, so the app adds nothing either); no NaN over the
whole run; every M/V crease folds to the side of curvedfold's 3D; and after the fold percent has
been raised in steps and the solver stepped until the shape stops changing or the step budget
ends, the largest axial strain of any edge and the RMS distance to curvedfold's folded state
(rigid fit, no reflection) are under the bounds below.

Budgets (CI has 90 minutes for everything): STEPS solver steps per file (18-39 s of
software WebGL a core example, measured on the loaded 2-core machine), the fold percent raised 0.25, 0.5, 0.75, 1.0 (1,000 steps each before the
last), the app's Damping setting at 0.03 (origami_simulator.DAMPING: at the app's default 0.45
every beam's damping also brakes a flap turning rigidly about its crease, and the fold creeps
towards the same rest state with a time constant of about 30,000 steps). The rest state is
curvedfold's folded state because every edge of the file carries its own dihedral angle as its
fold angle, the rulings included (hygiene.bend_angles; written F, the app pulls them flat and
rests 0.18 mm RMS and 0.16 % strain away). Measured at 24,000 steps: strain 0.015-0.074 %, RMS
0.00-0.05 mm over the core FOLD files (docs/origami-simulator.md), so the issue's bounds hold:
max strain under 1 %, RMS under 2 mm.

The rotational designs (spheres, 600 mm discs of 2,000-3,000 vertices) are folded to
SPHERE_PERCENT of their fold angles only, with no bound on the shape: their boundary creases
fold by 89 to 176 degrees, and in the budget the solver reaches a shape only for a partial fold
(at the app's own Damping, as they were measured).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

import curvedfold as cf
from browser.origami_simulator import compare, fold_in_simulator, simulator_folder

pytestmark = [pytest.mark.browser, pytest.mark.slow]

EXAMPLES = sorted(p.stem for p in (Path(cf.__file__).parent / "examples").glob("*.toml"))
ROTATIONAL = {n for n in EXAMPLES if n.startswith("sphere")}
CORE = [n for n in EXAMPLES if n not in ROTATIONAL]
#: what was measured in the real client (docs/origami-simulator.md), and so what this tier holds
#: to. Left out, with the reason: an SVG with a slit (added-optimize: the app splits the cut line
#: into two sides itself and gets 336/836/500 vertices/edges/faces against the file's
#: 322/800/479, and its model stops moving at 100 % strain, a beam collapsed to zero length,
#: within 3,500 steps; two coincident B lines would be merged back by its vertex tolerance, so
#: an SVG cannot say the slit otherwise; the FOLD file folds); the spheres' SVG (the app's SVG
#: import of a 600 mm disc collapses within 2,500 steps where its FOLD import folds); the
#: spheres not yet measured (sphere-n6-skew, sphere-n8).
CASES = ([(n, "fold") for n in CORE] + [(n, "svg") for n in CORE if n != "added-optimize"]
         + [(n, "fold") for n in ("sphere-n5", "sphere-n6", "sphere-n6-k1") if n in ROTATIONAL])

STEPS = 18000
SPHERE_STEPS = 6000
SPHERE_PERCENT = 0.3
#: issue 16's bounds for a 200 mm sheet
STRAIN_MAX = 0.01
RMS_MAX_MM = 2.0


@pytest.fixture(scope="session")
def simulator(serve_folder):
    folder = simulator_folder()
    if folder is None:
        import os

        reason = "Origami Simulator's folder (../shared/origami-simulator) is not there"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    return serve_folder(folder)


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """``built(name) -> folder`` holding NAME.fold and NAME.svg, built once per session."""
    from curvedfold.cli import main

    root = tmp_path_factory.mktemp("examples")
    done: dict[str, Path] = {}

    def build(name: str) -> Path:
        if name not in done:
            spec = Path(cf.__file__).parent / "examples" / f"{name}.toml"
            out = root / name
            args = (["rotational", str(spec), "-o", str(out)] if name in ROTATIONAL else
                    ["build", str(spec), "-o", str(out), "--format", "svg,fold", "-q"])
            res = CliRunner().invoke(main, args)
            assert (out / f"{name}.fold").is_file() and (out / f"{name}.svg").is_file(), res.output
            done[name] = out
        return done[name]

    return build


@pytest.mark.parametrize(("name", "fmt"), CASES)
def test_origami_simulator_folds_the_bundled_examples(name, fmt, browser, simulator, built):
    folder = built(name)
    path = folder / f"{name}.{fmt}"
    if name in ROTATIONAL:
        # the app's own damping, as measured (a partial fold, no bound on the shape)
        plan = dict(percents=[0.1, 0.2, SPHERE_PERCENT], steps_per_percent=1000, budget=SPHERE_STEPS,
                    damping=None)
    else:
        plan = dict(percents=[0.25, 0.5, 0.75, 1.0], steps_per_percent=1000, budget=STEPS, tol=1e-5)
    answer = fold_in_simulator(browser, simulator, path, **plan)
    row = compare(answer, folder / f"{name}.fold", path)
    assert answer["ok"], answer.get("error")
    assert not answer["page_errors"], answer["page_errors"]
    # the same mesh as the FOLD file beside it: the simulator must read it whole
    fold_counts = compare({"ok": True, "results": {}}, folder / f"{name}.fold")["file_counts"]
    assert row["sim_counts"] == fold_counts, f"file {fold_counts} != simulator {row['sim_counts']}"
    assert row["nan_at"] is None, f"NaN after {row['nan_at']} steps"
    if name in ROTATIONAL:
        return  # a partial fold: no state of curvedfold's to compare with
    assert row["strain"] < STRAIN_MAX, row["strain"]
    assert row["creases_checked"] > 0 and row["wrong_side"] == 0, row["wrong_side"]
    assert row["rms_mm"] < RMS_MAX_MM, row["rms_mm"]
