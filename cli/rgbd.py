"""curvedfold rgbd synth | calibrate | reconstruct | fit: the RGBD pipeline of thesis chapter 5."""

from __future__ import annotations

import json
import re
import secrets
from pathlib import Path

import click
import numpy as np

from curvedfold.errors import CurvedFoldError

from ._common import (BadInput, check_targets, fail_input, library_errors, load_spec_file, model_of,
                      require_opencv,
                      overwrite_option, progress, say)
from .pattern import dot_seed_option, dots_option, make_pattern, parse_dots, pitch_option

camera_option = click.option("--camera", "camera", type=click.Path(dir_okay=False, path_type=Path),
                             help="Camera file (TOML): [colour], [depth], [depth_to_colour].")
spec_option = click.option("--spec", "spec", required=True, type=click.Path(dir_okay=False, path_type=Path),
                           help="The spec of the folded sheet (its crease pattern).")
board_option = click.option("--board", default="9x6", show_default=True,
                            help="Inner corners of the checkerboard, columns x rows.")
square_option = click.option("--square-mm", type=click.FloatRange(min=0, min_open=True), default=20.0,
                             show_default=True, help="Side of a checkerboard square.")


def _rig(path: Path | None):
    from curvedfold.exchange.capture import read_rig
    from curvedfold.rgbd.camera import Rig

    if path is None:
        return Rig.default()
    with library_errors():
        return read_rig(path)


def _check_folder(path: Path, overwrite: bool) -> None:
    """Refuse (exit 2) an output folder that exists with files in it, unless it is one this
    pipeline wrote and --overwrite is given (then it is replaced whole)."""
    from curvedfold.exchange.capture import FOLDER_MARKERS, folder_state

    state = folder_state(path)
    if state == "file":
        fail_input(f"{path} is a file; expected a folder to write")
    if state == "other":
        fail_input(f"{path} holds files of something else (none of {', '.join(FOLDER_MARKERS)}); "
                   "choose a new folder")
    if state == "ours" and not overwrite:
        fail_input(f"{path} exists; use --overwrite to replace it (the whole folder)")


def _write_json(path: Path, data) -> None:
    from curvedfold.exchange import write_atomic

    write_atomic(path, (json.dumps(data, indent=1) + "\n").encode())


#: --depth-scale presets: name -> mm per unit (docs/rgbd.md)
DEPTH_SCALES = {"mm": 1.0, "tum": 0.2, "100um": 0.1}


class DepthScale(click.ParamType):
    name = "MM_PER_UNIT"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        key = str(value).strip().lower()
        if key in DEPTH_SCALES:
            return DEPTH_SCALES[key]
        try:
            v = float(key)
        except ValueError:
            v = float("nan")
        if not (v > 0 and np.isfinite(v)):
            self.fail(f"expected millimetres per unit (a positive number) or one of "
                      f"{', '.join(DEPTH_SCALES)}, got {value!r}", param, ctx)
        return v



@click.group("rgbd")
def command() -> None:
    """RGBD captures of a folded sheet printed with a colour dot pattern (thesis chapter 5).

    synth makes a capture of a model (the test bed; no camera is needed), calibrate
    finds the cameras from checkerboard images, reconstruct names the dots and
    recovers each surface's point cloud, rulings and polygon model, and fit fits the
    spec's crease parameters to the capture."""
    require_opencv()


@command.command("synth")
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@camera_option
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Capture folder to write.")
@click.option("--frame", type=click.IntRange(min=0), default=None,
              help="Capture this frame of the spec's fold motion ([motion] or --to/--frames) [the design].")
@click.option("--to", "to", type=click.Choice(["flat", "folded"]), default=None, help="Motion towards.")
@click.option("--frames", type=click.IntRange(min=2), default=None, help="Frames of the motion.")
@click.option("--noise-mm", type=click.FloatRange(min=0), default=2.0, show_default=True,
              help="Gaussian depth noise (sigma).")
@click.option("--tilt-deg", type=float, default=20.0, show_default=True,
              help="View direction from the sheet's mean normal.")
@click.option("--azimuth-deg", type=float, default=30.0, show_default=True)
@click.option("--distance-mm", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Colour camera to the sheet's centre [fits the frame].")
@click.option("--seed", type=int, default=0, show_default=True, help="Noise seed.")
@click.option("--light", type=click.FloatRange(min=0, min_open=True), default=1.0, show_default=True,
              help="Brightness of the light (0.3: a dim room).")
@click.option("--blur-px", type=click.FloatRange(min=0), default=0.8, show_default=True,
              help="Gaussian blur of the colour image (sigma, pixels).")
@click.option("--noise", "colour_noise", type=click.FloatRange(min=0), default=2.0, show_default=True,
              help="Gaussian noise of the colour image (sigma, 8-bit levels).")
@click.option("--depth-scale", type=DepthScale(), default=1.0, show_default=True,
              help="Millimetres per unit of depth.png to write (tum: 0.2).")
@click.option("--depth-frame", type=click.Choice(["depth", "colour"]), default="depth", show_default=True,
              help="Write depth as the depth camera sees it, or aligned to the colour image.")
@click.option("--views", type=click.IntRange(min=0), default=20, show_default=True,
              help="Checkerboard views to render for calibration (0: none).")
@board_option
@square_option
@dots_option
@dot_seed_option
@pitch_option
@overwrite_option
def synth(spec, camera, out_dir, frame, to, frames, noise_mm, tilt_deg, azimuth_deg, distance_mm, seed, light,
          blur_px, colour_noise, depth_scale, depth_frame, views, board, square_mm, dots, dot_seed, pitch_mm,
          overwrite):
    """Render a synthetic capture of SPEC: OUT/rgb.png, depth.png (16-bit, --depth-scale mm per
    unit), capture.toml, truth.json, pattern.json, camera.true.toml, and
    checkerboard/colour_NN.png, ir_NN.png for calibrate. The folder is written whole (a
    re-run with --overwrite replaces it, leaving nothing of the earlier capture).

    The camera file is the true device (default: Table 5-1's, with a small distortion)."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.capture import capture_toml, rig_toml, whole_folder, write_image
    from curvedfold.rgbd import synth as sy

    rig = _rig(camera)
    s = load_spec_file(spec)
    model = model_of(s)
    pattern = make_pattern(model, dots, dot_seed, pitch_mm)
    mesh = None
    if frame is not None:
        with library_errors():
            motion = s.fold_motion(frames=frames, to=to)
        if frame >= motion.n_frames:
            fail_input(f"--frame {frame} is outside the motion's frames 0-{motion.n_frames - 1}")
        mesh = motion.mesh(frame)
    _check_folder(out_dir, overwrite)
    settings = sy.Settings(depth_noise_mm=noise_mm, tilt_deg=tilt_deg, azimuth_deg=azimuth_deg,
                           distance_mm=distance_mm, seed=seed, light=light, blur_px=blur_px,
                           colour_noise=colour_noise, depth_scale_mm=depth_scale, depth_frame=depth_frame)
    with library_errors():
        cap = sy.capture(model, pattern, rig, mesh=mesh, settings=settings)
    capture_id = f"{model.name}-{'design' if frame is None else f'frame{frame}'}-{secrets.token_hex(4)}"
    truth = dict(cap.truth, capture=capture_id, spec=str(spec), frame=frame, model=model.name)
    with whole_folder(out_dir) as tmp:
        write_image(tmp / "rgb.png", cap.rgb, capture_id=capture_id)
        write_image(tmp / "depth.png", cap.depth, capture_id=capture_id)
        _write_json(tmp / "truth.json", truth)
        _write_json(tmp / "pattern.json", pattern.to_dict())
        write_atomic(tmp / "camera.true.toml",
                     rig_toml(rig, comment="the true cameras of this synthetic capture").encode())
        write_atomic(tmp / "capture.toml", capture_toml(depth_scale_mm=depth_scale, depth_frame=depth_frame).encode())
        if views:
            (tmp / "checkerboard").mkdir()
            boards = sy.board_views(rig, views=views, board=parse_dots(board), square_mm=square_mm, seed=seed)
            with progress(range(views), "checkerboards") as bar:
                for i, (colour, amplitude, _) in zip(bar, boards):
                    write_image(tmp / "checkerboard" / f"colour_{i:02d}.png", colour)
                    write_image(tmp / "checkerboard" / f"ir_{i:02d}.png", amplitude)
    seen = int(np.sum(truth["dots"]["visible"]))
    say(f"wrote {out_dir}: capture {capture_id}, {seen} dots visible, {views} checkerboard views")


@command.command("calibrate")
@click.argument("images", nargs=-1, required=True, type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Camera file to write (TOML).")
@board_option
@square_option
@click.option("--corners", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="JSON of corners given by hand: {image file name: [[x, y], ...]}, board order.")
@click.option("--free-k3", is_flag=True, help="Fit the sixth-order radial distortion too.")
@overwrite_option
def calibrate(images, out, board, square_mm, corners, free_k3, overwrite):
    """Calibrate both cameras and the depth-to-colour transform from checkerboard IMAGES:
    colour_NN.png (colour camera) and ir_NN.png (the depth camera's amplitude image) of the
    same views, paired by NN."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.capture import read_image, rig_toml
    from curvedfold.rgbd.calibrate import CalibrationError, calibrate_rig, find_corners

    check_targets([out], overwrite)
    cols, rows = parse_dots(board)  # the board is given columns x rows
    n_corners = cols * rows
    hand = {}
    if corners is not None:
        try:
            hand = json.loads(corners.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
            fail_input(f"{corners}: cannot read it as JSON ({err})")
        if not isinstance(hand, dict):
            fail_input(f"{corners}: expected an object {{image name: [[x, y], ...]}}")
    views: dict[str, dict[str, np.ndarray | None]] = {}
    sizes = {}
    for path in images:
        m = re.search(r"(colour|color|rgb|ir|depth)[_-]?(\d+)", path.stem, re.IGNORECASE)
        if m is None:
            fail_input(f"{path}: expected a name like colour_NN.png or ir_NN.png")
        kind = "colour" if m.group(1).lower() in ("colour", "color", "rgb") else "depth"
        with library_errors():
            image, _ = read_image(path, kind="grey")
        sizes.setdefault(kind, image.shape[::-1])
        if image.shape[::-1] != sizes[kind]:
            fail_input(f"{path}: expected {sizes[kind][0]} x {sizes[kind][1]} pixels like the other "
                       f"{kind} images, got {image.shape[1]} x {image.shape[0]}")
        if path.name in hand:
            pts = np.asarray(hand[path.name], dtype=float)
            if pts.shape != (n_corners, 2):
                fail_input(f"{corners}: {path.name}: expected {n_corners} corners [x, y], got shape {pts.shape}")
        else:
            pts = find_corners(image, (cols, rows))
        views.setdefault(m.group(2), {})[kind] = pts
    keys = sorted(views)
    colour = [views[k].get("colour") for k in keys]
    depth = [views[k].get("depth") for k in keys]
    if "colour" not in sizes or "depth" not in sizes:
        fail_input("expected both colour_NN and ir_NN images")
    try:
        cal = calibrate_rig(colour, depth, colour_size=sizes["colour"], depth_size=sizes["depth"],
                            board=(cols, rows), square_mm=square_mm, fix_k3=not free_k3)
    except CalibrationError as err:
        raise BadInput(str(err)) from None
    found = f"corners found in {sum(c is not None for c in colour)} colour, {sum(d is not None for d in depth)} depth views"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, rig_toml(cal.rig, comment=f"calibrated from {len(keys)} views; {found}; RMS reprojection "
                               f"{cal.colour_rms:.3f} / {cal.depth_rms:.3f} / {cal.stereo_rms:.3f} px").encode())
    click.echo(f"views {cal.views} ({found})\nRMS reprojection: colour {cal.colour_rms:.3f} px, depth "
               f"{cal.depth_rms:.3f} px, stereo {cal.stereo_rms:.3f} px")
    say(f"wrote {out}")


capture_options = [
    click.option("--pattern", "pattern_file", type=click.Path(dir_okay=False, path_type=Path), default=None,
                 help="The printed dot pattern (the .json `curvedfold pattern` wrote) [the capture's "
                      "pattern.json; else --dots/--dot-seed/--pitch-mm must be given]."),
    click.option("--depth-scale", type=DepthScale(), default=None,
                 help="Millimetres per unit of depth.png, or a preset: mm (1.0: RealSense, Kinect, "
                      "Azure Kinect, most SDKs), tum (0.2: TUM RGB-D, 5000 per metre), 100um (0.1) "
                      "[capture.toml's depth_scale_mm, else 1.0]."),
    click.option("--depth-frame", type=click.Choice(["depth", "colour"]), default=None,
                 help="depth.png in the depth camera's pixels (raw) or aligned to rgb.png (colour) "
                      "[capture.toml's depth_frame, else depth]."),
    click.option("--accept-poor", is_flag=True,
                 help="Exit 0 even when a quality figure is outside its threshold (still warned)."),
]


def _capture_options(f):
    for option in reversed(capture_options):
        f = option(f)
    return f


def _given(name: str) -> bool:
    from click.core import ParameterSource

    return click.get_current_context().get_parameter_source(name) == ParameterSource.COMMANDLINE


def _load_capture(capture: Path, camera: Path | None, spec: Path, dots: str, dot_seed: int, pitch,
                  pattern_file, depth_scale, depth_frame, *, for_fit: bool = False):
    """Everything a reconstruction needs, checked before any work: the spec (and, for a fit,
    that the fit can take it), how to read the depth, the cameras, the images, the pattern."""
    from curvedfold.exchange.capture import read_capture, read_capture_settings
    from curvedfold.rgbd.pattern import DotPattern

    model = model_of(load_spec_file(spec))
    if for_fit:
        from curvedfold.rgbd.fit import check_fittable

        try:
            check_fittable(model)
        except CurvedFoldError as err:
            fail_input(f"{spec}: {err}")
    with library_errors():
        settings = read_capture_settings(capture) if capture.is_dir() else {}
    depth_frame = depth_frame or settings.get("depth_frame", "depth")
    depth_scale = depth_scale or settings.get("depth_scale_mm", 1.0)
    if camera is None and (capture / "camera.toml").exists():
        camera = capture / "camera.toml"
    if camera is None:
        from curvedfold.rgbd.camera import Rig

        say("warning: no camera file (--camera, or camera.toml in the capture): using the default rig "
            "(Table 5-1's DepthSense 325 guessed); calibrate yours with `curvedfold rgbd calibrate`")
        rig = Rig.default()
        if depth_frame == "colour":
            rig = Rig(rig.colour, rig.colour, np.eye(3), np.zeros(3))
    else:
        from curvedfold.exchange.capture import read_rig

        with library_errors():
            rig = read_rig(camera, depth_required=depth_frame == "depth")
    with library_errors():
        rgb, depth, pattern, truth = read_capture(capture, rig, depth_frame=depth_frame)
    source = capture / "pattern.json"
    if pattern_file is not None:
        from curvedfold.exchange.capture import read_json

        with library_errors():
            pattern = read_json(pattern_file)
        source = pattern_file
    if pattern is not None:
        try:
            pattern = DotPattern.from_dict(pattern)
        except (KeyError, TypeError, ValueError) as err:
            fail_input(f"{source}: not a dot pattern ({err})")
    elif any(_given(n) for n in ("dots", "dot_seed", "pitch_mm")):
        pattern = make_pattern(model, dots, dot_seed, pitch)
    else:
        fail_input(f"{capture}: no pattern.json: give the printed pattern with --pattern FILE (the .json "
                   "`curvedfold pattern` wrote beside the SVG), or --dots/--dot-seed/--pitch-mm as printed")
    return rig, rgb, depth, model, pattern, truth, depth_scale, depth_frame


def _stage(name: str) -> None:
    """The reconstruction's stage on a terminal (stderr), nothing when piped."""
    import sys

    if sys.stderr.isatty():
        click.echo(f"\r\033[K{name} ..." if name else "\r\033[K", nl=False, err=True)


def _reconstruct(capture, rig, rgb, depth, model, pattern, rulings, depth_scale, depth_frame):
    from curvedfold.rgbd.reconstruct import CaptureError, reconstruct

    with library_errors():
        try:
            rec = reconstruct(rgb, depth, rig, model, pattern, rulings=rulings, progress=_stage,
                              depth_scale=depth_scale, depth_frame=depth_frame)
            _stage("")
            return rec
        except CaptureError as err:
            _stage("")
            raise BadInput(f"{capture}: {err}") from None


def _quality_line(q: dict) -> str:
    return (f"quality: named {100 * q['named_fraction']:.1f} % of {q['dot_like_blobs']} dot-like blobs, "
            f"3D spacing {q['spacing_ratio']:.3f} x print, dot residual {q['dot_residual_mm']:.2f} mm, "
            f"{q['outliers']} outlier dot(s), reprojection {q['reprojection_px']:.2f} px")


def _verdict(problems: list[str], accept_poor: bool) -> None:
    """Warnings on stderr for the figures outside their thresholds; exit 1 unless --accept-poor."""
    for p in problems:
        say(f"warning: {p}")
    if problems and not accept_poor:
        raise click.ClickException(f"{len(problems)} quality figure(s) outside their thresholds (outputs "
                                   "written; --accept-poor to exit 0)")


@command.command("reconstruct")
@click.argument("capture", type=click.Path(file_okay=False, path_type=Path))
@camera_option
@spec_option
@click.option("-o", "--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option("--no-rulings", is_flag=True, help="Skip the ruling estimation (the slowest stage).")
@_capture_options
@dots_option
@dot_seed_option
@pitch_option
@overwrite_option
def reconstruct_cmd(capture, camera, spec, out_dir, no_rulings, pattern_file, depth_scale, depth_frame, accept_poor,
                    dots, dot_seed, pitch_mm, overwrite):
    """Reconstruct CAPTURE (rgb.png, depth.png; docs/rgbd.md): OUT/dots.json (named dots, pixel,
    sheet and 3D positions, outlier flags), cloud.ply (the coloured point cloud), surface_K.ply,
    rulings.json and polygon.obj (each surface's rulings and faces), summary.json (with the
    quality figures).

    Exit 1 when a quality figure is outside its threshold (warned on stderr; the files are
    written), unless --accept-poor."""
    from curvedfold.exchange import write_atomic
    from curvedfold.exchange.capture import polygon_obj, whole_folder, write_ply

    rig, rgb, depth, model, pattern, _, scale, frame = _load_capture(
        capture, camera, spec, dots, dot_seed, pitch_mm, pattern_file, depth_scale, depth_frame)
    _check_folder(out_dir, overwrite)
    rec = _reconstruct(capture, rig, rgb, depth, model, pattern, not no_rulings, scale, frame)
    d = rec.dots
    summary = rec.summary()
    problems = rec.problems()
    summary["problems"] = problems
    with whole_folder(out_dir) as tmp:
        _write_json(tmp / "dots.json", {
            "dots": [{"row": int(r), "col": int(c), "pixel": p.round(3).tolist(), "sheet_mm": u.round(4).tolist(),
                      "xyz_mm": None if not np.isfinite(x[0]) else x.round(4).tolist(), "surface": int(s),
                      "misfit_mm": None if not np.isfinite(e) else round(float(e), 4), "outlier": bool(o)}
                     for r, c, p, u, x, s, e, o in zip(d["row"], d["col"], d["pixel"], d["uv"], d["xyz"],
                                                       d["surface"], d["misfit_mm"], d["outlier"])]})
        write_ply(tmp / "cloud.ply", rec.cloud.points, rec.cloud.rgb)
        for k in range(len(rec.surfaces)):
            part = rec.surface_cloud.of(k)
            write_ply(tmp / f"surface_{k}.ply", part.points)
        _write_json(tmp / "rulings.json", {"surfaces": [None if r is None else r.to_dict() for r in rec.rulings]})
        write_atomic(tmp / "polygon.obj", polygon_obj(rec.rulings))
        _write_json(tmp / "summary.json", summary)
    click.echo(f"dots: {summary['blobs']} blobs, {summary['named']} named "
               f"({summary['named_from_windows']} by windows), {summary['lifted']} in 3D; "
               f"{summary['cloud_points']} depth points")
    for k, s in enumerate(summary["surfaces"]):
        click.echo(f"surface {k}: {s['area_mm2']:.0f} mm2, {s['points']} points, {s['dots']} dots, "
                   f"{s['rulings'] if s['rulings'] is not None else '-'} rulings, "
                   f"{s['faces'] if s['faces'] is not None else '-'} faces")
    click.echo(_quality_line(rec.quality))
    say(f"wrote {out_dir}")
    _verdict(problems, accept_poor)


def fitted_spec(spec_path: Path, result) -> str:
    """The spec file with crease[0]'s free control values replaced by the fit's."""
    from curvedfold.exchange.capture import dumps_toml
    from curvedfold.spec import from_api, read_spec_data

    data, _ = read_spec_data(spec_path)
    crease = data["crease"][0]
    for field, values in result.controls.items():
        key, v = from_api(field, np.asarray(values, dtype=float))
        crease[key] = v.round(6).tolist() if v.ndim else round(float(v), 6)
    return (f"# fitted by curvedfold rgbd fit to a capture: dot RMS {result.dot_rms:.3f} mm, "
            f"cloud RMS {result.cloud_rms:.3f} mm\n" + dumps_toml(data))


@command.command("fit")
@click.argument("capture", type=click.Path(file_okay=False, path_type=Path))
@camera_option
@spec_option
@click.option("-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The fitted spec to write (TOML).")
@click.option("--report", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the fit's residuals, controls, pose and quality figures (JSON).")
@_capture_options
@dots_option
@dot_seed_option
@pitch_option
@overwrite_option
def fit_cmd(capture, camera, spec, out, report, pattern_file, depth_scale, depth_frame, accept_poor, dots, dot_seed,
            pitch_mm, overwrite):
    """Fit SPEC's crease parameters (the control values that keep the printed crease: alpha and
    tau in mode 2d) and its pose to CAPTURE; write the fitted spec to OUT. Outlier dots are
    left out.

    Exit 1 when a quality figure of the capture or the fit is outside its threshold (warned on
    stderr; the files are written), unless --accept-poor."""
    from curvedfold.exchange import write_atomic
    from curvedfold.rgbd.fit import fit_model
    from curvedfold.rgbd.quality import fit_quality, problems

    check_targets([out] + ([report] if report else []), overwrite)
    rig, rgb, depth, model, pattern, _, scale, frame = _load_capture(
        capture, camera, spec, dots, dot_seed, pitch_mm, pattern_file, depth_scale, depth_frame, for_fit=True)
    rec = _reconstruct(capture, rig, rgb, depth, model, pattern, False, scale, frame)
    d, sc = rec.dots, rec.surface_cloud
    uv, xyz = rec.fit_dots()
    with library_errors():
        result = fit_model(model, uv, xyz, sc.uv, sc.points)
        fq = fit_quality(result, rig, pattern, d["uv"], (d["row"], d["col"]))
    figures = dict(rec.quality, **fq)
    found = problems(figures)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, fitted_spec(spec, result).encode())
    if report:
        _write_json(report, dict(result.to_dict(), quality=figures, problems=found))
    click.echo(f"fit: {result.evaluations} evaluations; dot RMS {result.dot_rms:.3f} mm "
               f"({int(np.isfinite(xyz[:, 0]).sum())} dots; left out: {int(d['outlier'].sum())} outliers by their "
               f"neighbours, {result.left_out} by the fit), cloud RMS {result.cloud_rms:.3f} mm; alpha off by up to "
               f"{fq['alpha_bound_deg']:.3f} deg (standard error {fq['alpha_se_deg']:.3f} + 2 x "
               f"{fq['alpha_spread_deg']:.3f} against the dots alone); "
               f"named {100 * fq['seen_named_fraction']:.1f} % of the {fq['seen_dots']} dots the model shows")
    for field, values in result.controls.items():
        v = np.asarray(values, dtype=float)
        shown = np.degrees(v).round(3) if field.startswith(("alpha", "beta")) else v.round(6)
        click.echo(f"  {field}{' (deg)' if field.startswith(('alpha', 'beta')) else ''}: {shown.tolist()}")
    click.echo(_quality_line(rec.quality))
    say(f"wrote {out}" + (f", {report}" if report else ""))
    _verdict(found, accept_poor)
