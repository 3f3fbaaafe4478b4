"""Pictures: `curvedfold render`, curvedfold.picture and the PNG writer."""

from __future__ import annotations

import io

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import curvedfold as cf
from curvedfold.cli import main
from curvedfold.picture import LINES, VIEWS, filmstrip, frames, render
from designs import DESIGNS, make_crease, one_crease_toml

RED = np.array(LINES["M"][0])
BLUE = np.array(LINES["V"][0])


def model(assignment="mountain", samples=40, alpha=None):
    design = dict(DESIGNS["2d"][0])
    if alpha is not None:
        design["alpha_deg"] = [alpha] * len(design["alpha_deg"])
        if alpha == 0:
            design["tau"] = [0.0] * len(design["tau"])
    crease = make_crease("2d", design, samples, assignment=assignment)
    return cf.FoldModel(cf.Paper.rectangle(200.0, 200.0), (crease,), name="pic")


def near(image, rgb, tol=30):
    return np.all(np.abs(image.astype(int) - rgb) <= tol, axis=-1)


def paper_pixels(image):
    """Pixels that are not the background (the sheet, its lines)."""
    return np.any(np.abs(image.astype(int) - 250) > 6, axis=-1)


def test_render_shows_the_mountain_red_and_the_valley_blue():
    m = render(model("mountain"), size=(320, 240), legend=False, title="")
    v = render(model("valley"), size=(320, 240), legend=False, title="")
    assert m.shape == v.shape == (240, 320, 3) and m.dtype == np.uint8
    assert near(m, RED).sum() > 100 and near(m, BLUE).sum() == 0
    assert near(v, BLUE).sum() > 100 and near(v, RED).sum() == 0
    assert 0.1 < paper_pixels(m).mean() < 0.9


def test_the_top_view_of_the_flat_sheet_is_its_square_outline():
    image = render(model(alpha=0.0), view="top", size=(300, 300), legend=False, title="")
    ys, xs = np.nonzero(paper_pixels(image))
    w, h = xs.max() - xs.min(), ys.max() - ys.min()
    assert abs(w - h) <= 3 and w > 200  # a 200 x 200 mm sheet, framed with a margin
    # seen edge on from the front, the flat sheet is a line a few pixels thick
    edge = render(model(alpha=0.0), view="front", size=(300, 300), legend=False, title="")
    ys, _ = np.nonzero(paper_pixels(edge))
    assert ys.max() - ys.min() <= 6


def test_views_differ_and_azimuth_elevation_override_the_view():
    m = model()
    pics = {v: render(m, view=v, size=(160, 120), legend=False, title="") for v in VIEWS}
    for a in VIEWS:
        for b in VIEWS:
            if a < b:
                assert np.abs(pics[a].astype(int) - pics[b]).mean() > 2, (a, b)
    same = render(m, view="side", azimuth=-60, elevation=30, size=(160, 120), legend=False, title="")
    assert np.array_equal(same, pics["iso"])


def test_hidden_creases_are_not_drawn():
    """Seen from a little below the sheet's level, a wing of a strongly folded sheet hides part
    of the crease and rulings: the same lines drawn without the depth test show more red."""
    from curvedfold import picture

    m = model(alpha=60.0)
    mesh = m.mesh()
    cam = picture.camera_for([mesh], azimuth=-90, elevation=-5)
    tested = picture._panel_3d(mesh, cam, 200, 150, 2)
    canvas = picture._Canvas.blank(300, 400)
    fit = picture._projection_fit([mesh], cam, 400, 300)
    picture._shade(canvas, mesh, cam, *fit)
    scale, lo = fit

    def project(p):
        c = cam.to_camera(p)
        return (c[:, 0] / c[:, 2] - lo[0]) * scale, (c[:, 1] / c[:, 2] - lo[1]) * scale, c[:, 2]

    picture._draw_edges(canvas, mesh, mesh.vertices_3d, project, ss=2, depth_tol=None)
    assert near(canvas.rgb, RED).sum() > near(tested, RED).sum()


def test_pattern_beside_and_filmstrip_layout():
    m = model()
    both = render(m, size=(320, 240), pattern=True)
    assert both.shape[0] == 240 and both.shape[1] == 320 + 240  # a square sheet: a square panel
    motion = m.motion(frames=4)
    pics = frames(motion, size=(120, 90), supersample=2)
    assert len(pics) == 4 and all(p.shape == (90, 120, 3) for p in pics)
    assert np.abs(pics[0].astype(int) - pics[-1]).mean() > 1  # the sheet moves
    strip = filmstrip(motion, columns=2, size=(120, 90), supersample=2)
    assert strip.shape[1] == 2 * 120 + 6 and strip.shape[0] > 2 * 90


def test_export_png_and_bad_size():
    from curvedfold.errors import ExportError
    from curvedfold.exchange import to_bytes

    data = to_bytes(model(), "png")
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert Image.open(io.BytesIO(data)).size[1] == 600
    with pytest.raises(ExportError, match="picture size"):
        render(model(), size=(5, 5000))


def test_rgbd_render_names_still_work():
    from curvedfold.raster import cast
    from curvedfold.rgbd import render as rgbd_render

    assert rgbd_render.cast is cast and callable(rgbd_render.rasterise) and rgbd_render.Hits


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(one_crease_toml("small", 30))
    return path


def test_cli_render_picture_filmstrip_animation_and_errors(spec, tmp_path):
    runner = CliRunner()
    out = tmp_path / "o" / "a.png"
    r = runner.invoke(main, ["render", str(spec), "-o", str(out), "--size", "200x150", "--view", "top", "--pattern"])
    assert r.exit_code == 0, r.output
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (150, 350, 3) and near(img, BLUE).sum() > 50
    r = runner.invoke(main, ["render", str(spec), "-o", str(out), "--size", "200x150"])
    assert r.exit_code == 2 and "exists" in r.output
    anim = tmp_path / "anim.png"
    r = runner.invoke(main, ["render", str(spec), "-o", str(anim), "--frames", "3", "--animate", "--size", "120x90"])
    assert r.exit_code == 0, r.output
    with Image.open(anim) as im:
        assert im.n_frames == 3 and im.size == (120, 90)
    strip = tmp_path / "strip.png"
    r = runner.invoke(main, ["render", str(spec), "-o", str(strip), "--frames", "3", "--columns", "3",
                             "--size", "120x90"])
    assert r.exit_code == 0 and Image.open(strip).size[0] == 3 * 120 + 2 * 6
    for args, message in ((["-o", str(tmp_path / "x.jpg")], ".png"),
                          (["-o", str(tmp_path / "x.png"), "--size", "10x10"], "16 to"),
                          (["-o", str(tmp_path / "x.png"), "--animate"], "needs a motion"),
                          (["-o", str(tmp_path / "x.png"), "--view", "under"], "under")):
        r = runner.invoke(main, ["render", str(spec), *args])
        assert r.exit_code == 2 and message in r.output, (args, r.output)
        assert "Traceback" not in r.output
