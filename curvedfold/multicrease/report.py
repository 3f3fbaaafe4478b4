"""The report of a whole sheet (Tables 8-1, 8-2): :class:`SheetReport`."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..collision import self_intersections
from ..developability import DevelopabilityReport, angle_sum_errors, face_flatness, face_isometry
from .costs import crossing_pairs, cost_beta, cost_tau, _surface_cost_a
from .design import _primary_surfaces, side_letter

if TYPE_CHECKING:
    from .sheet import Sheet


@dataclass(frozen=True)
class SheetReport(DevelopabilityReport):
    """The report of a whole sheet: the core's figures over all of its mesh, plus one
    entry per crease (:attr:`creases`; for an added crease the figures of Tables 8-1
    and 8-2: angle sums on its vertices, flatness of the faces inside and outside it)."""

    creases: tuple = ()
    gap_max: float = 0.0  #: widest gap along a straight extension of an added crease, mm

    @property
    def failures(self) -> list[str]:
        out = list(super().failures)
        for c in self.creases:
            if c["crease"] > 0 and c["undefined_rulings"]:
                out.append(f"crease[{c['crease']}]: {c['undefined_rulings']} outer rulings undefined"
                           " (k sin(alpha) = 0 with torsion: an inflection of the fold)")
        for c in self.creases:
            if c.get("fans_crossed"):
                out.append(f"crease[{c['crease']}] crosses {c['fans_crossed']} ruling fan(s) of"
                           f" crease[{c['on']}] (at its knots, where that surface is planar: the"
                           " crease cannot fold there, which is not modelled)")
        if self.gap_max > self.tolerance.isometry_mm:
            out.append(f"a gap of {self.gap_max:.3g} mm opens along the straight extension of an"
                       " added crease (its end lies inside the sheet; extend it to the outline)")
        return out

    def rows(self):
        rows = list(super().rows())
        rows.append(("gap at crease extensions max [mm]", f"{self.gap_max:.3e}",
                     f"{self.tolerance.isometry_mm:.3e}",
                     "ok" if self.gap_max <= self.tolerance.isometry_mm else "FAIL"))
        return rows

    def to_text(self) -> str:
        lines = [super().to_text(), "", "per crease (Tables 8-1, 8-2: angle sums on the crease's vertices;"
                 " flatness of the faces between rulings inside and outside it)"]
        head = ("crease", "on", "M/V", "alpha [deg]", "angle-sum avg/max [deg]",
                "flat in avg/max [mm]", "flat out avg/max [mm]", "crossings", "Cost_A [mm^2]",
                "Cost_tau [1/mm]", "Cost_beta [deg]", "ends", "gap [mm]")
        rows = [head]
        for c in self.creases:
            on = "-" if c["on"] is None else f"{c['on']} {c['side'][0].upper()}"
            rows.append((str(c["crease"]), on, c["assignment"][0].upper(),
                         f"{c['alpha_min_deg']:.2f}..{c['alpha_max_deg']:.2f}",
                         f"{c['angle_sum_avg_deg']:.2e} / {c['angle_sum_max_deg']:.2e}",
                         f"{c['flatness_inside_avg']:.2e} / {c['flatness_inside_max']:.2e}",
                         f"{c['flatness_outside_avg']:.2e} / {c['flatness_outside_max']:.2e}",
                         str(c["crossings"]), f"{c['crossing_area']:.2e}",
                         "-" if c["cost_tau"] is None else f"{c['cost_tau']:.2e}",
                         "-" if c["cost_beta_deg"] is None else f"{c['cost_beta_deg']:.3f}",
                         "/".join(c["ends"]), f"{max(c['gaps']):.2e}"))
        widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
        for r in rows:
            lines.append("  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip())
        for c in self.creases:
            if c.get("optimisation"):
                o = c["optimisation"]
                line = (f"crease[{c['crease']}] optimised ({o['method']}, {o['evaluations']} evaluations):"
                        f" {o['cost']} {o['before']:.4g} -> {o['after']:.4g}")
                if o["then"]:
                    line += f"; then {o['then']} {o['then_before']:.4g} -> {o['then_after']:.4g}"
                lines.append(line)
        return "\n".join(lines)


def _mean_max(v, m):
    return (float(v[m].mean()), float(v[m].max())) if np.any(m) else (0.0, 0.0)


def _flatness_figures(flat, inside, outside) -> dict:
    (ia, im), (oa, om) = _mean_max(flat, inside), _mean_max(flat, outside)
    return {"flatness_inside_avg": ia, "flatness_inside_max": im,
            "flatness_outside_avg": oa, "flatness_outside_max": om}


def _crossing_figures(primary, geos) -> tuple[dict, dict]:
    """Crossing pairs and Cost_A Eq. (7.1) of every surface of the sheet, its rulings ending
    at the next crease on it: ``({(crease, side): pairs}, {(crease, side): mm^2})``."""
    surfaces = _primary_surfaces(primary)
    for g in geos:
        surfaces[(g.index, g.crease.side)] = g.outer
    clipped = {}
    for key, srf in surfaces.items():
        length = np.array(srf.length)
        for g in geos:
            if (g.crease.on, g.crease.side) == key:
                sel = g.ruling >= 0
                idx = g.ruling[sel]
                length[idx] = np.minimum(length[idx], np.linalg.norm(g.x2d[sel] - srf.origin_2d[idx], axis=1))
        clipped[key] = replace(srf, length=length)
    crossings = {key: len(crossing_pairs(s)) for key, s in clipped.items()}
    areas = {key: _surface_cost_a(s) for key, s in clipped.items()}
    return crossings, areas


def _primary_entry(sheet, mesh, paths, ang_all, flat, base, crossings, areas) -> dict:
    """The per-crease entry of the primary crease (crease 0)."""
    between = mesh.face_between_rulings
    c0 = sheet.model.crease
    p0 = paths.get(0, np.zeros(0, dtype=int))
    p0 = p0[mesh.vertex_interior[p0]] if len(p0) else p0
    a0 = np.degrees(np.abs(ang_all[p0])) if len(p0) else np.zeros(1)
    return {
        "crease": 0, "on": None, "side": None, "assignment": c0.assignment,
        "alpha_min_deg": base.alpha_min_deg, "alpha_max_deg": base.alpha_max_deg,
        "angle_sum_avg_deg": float(a0.mean()), "angle_sum_max_deg": float(a0.max()),
        **_flatness_figures(flat, between & (mesh.face_crease == 0) & (mesh.face_side == "L"),
                            between & (mesh.face_crease == 0) & (mesh.face_side == "R")),
        "crossings": crossings[(0, "left")] + crossings[(0, "right")],
        "crossing_area": areas[(0, "left")] + areas[(0, "right")],
        "cost_tau": None, "cost_beta_deg": None, "undefined_rulings": base.undefined_rulings,
        "ends": ["primary", "primary"], "gaps": [0.0, 0.0], "geodesic_error": 0.0,
        "optimisation": None, "samples": int(c0.samples)}


def _added_entry(g, opt, mesh, paths, ang_all, flat, crossings, areas) -> dict:
    """The per-crease entry of an added crease (Tables 8-1, 8-2)."""
    between = mesh.face_between_rulings
    pj = paths[g.index]
    pin = pj[mesh.vertex_interior[pj]]
    aj = np.degrees(np.abs(ang_all[pin])) if len(pin) else np.zeros(1)
    on_path = np.zeros(len(mesh.vertices_2d), dtype=bool)
    on_path[pj] = True
    touches = np.add.reduceat(on_path[mesh.face_indices], mesh.face_offsets[:-1]) >= 2
    inner_letter = side_letter(g.crease.side)
    inside = between & touches & (mesh.face_crease == g.crease.on) & (mesh.face_side == inner_letter)
    outside = between & (mesh.face_crease == g.index)
    key = (g.index, g.crease.side)
    return {
        "crease": g.index, "on": int(g.crease.on), "side": g.crease.side,
        "assignment": g.assignment,
        "alpha_min_deg": float(np.degrees(g.alpha.min())), "alpha_max_deg": float(np.degrees(g.alpha.max())),
        "angle_sum_avg_deg": float(aj.mean()), "angle_sum_max_deg": float(aj.max()),
        **_flatness_figures(flat, inside, outside),
        "crossings": crossings[key], "crossing_area": areas[key],
        "cost_tau": cost_tau(g), "cost_beta_deg": float(np.degrees(cost_beta(g))),
        "undefined_rulings": int(g.undefined.sum()), "ends": list(g.end_kind),
        "gaps": list(g.gaps), "geodesic_error": g.geodesic_error,
        "optimisation": None if opt is None else opt.to_dict(), "samples": int(g.curved.sum()),
        "fans_crossed": g.fans_crossed}


def _sheet_report(sheet: Sheet, tol, collisions: bool) -> SheetReport:
    """The whole sheet's report: the core's figures over its mesh, and one entry per crease
    (:func:`_primary_entry`, :func:`_added_entry`)."""
    built = sheet.build()
    mesh, geos, opts, paths = built.mesh, built.geometries, built.optimisations, built.paths
    primary = sheet.primary
    base = primary.report(tolerance=tol)
    ang = angle_sum_errors(mesh)
    ang_all = np.zeros(len(mesh.vertices_2d))
    ang_all[mesh.vertex_interior] = ang
    flat = face_flatness(mesh)
    iso = face_isometry(mesh)
    between = mesh.face_between_rulings
    crossings, areas = _crossing_figures(primary, geos)
    creases = [_primary_entry(sheet, mesh, paths, ang_all, flat, base, crossings, areas)]
    creases += [_added_entry(g, opt, mesh, paths, ang_all, flat, crossings, areas)
                for g, opt in zip(geos, opts)]
    c0 = sheet.model.crease
    fl_avg, fl_max = _mean_max(flat, between)
    l_avg, l_max = _mean_max(flat, between & (mesh.face_side == "L"))
    r_avg, r_max = _mean_max(flat, between & (mesh.face_side == "R"))
    n_coll = None
    if collisions:
        n_coll = int(len(self_intersections(mesh)))
    return SheetReport(
        name=sheet.name, samples=int(c0.samples),
        angle_sum_avg=float(np.abs(ang).mean()) if len(ang) else 0.0,
        angle_sum_max=float(np.abs(ang).max()) if len(ang) else 0.0,
        flatness_avg=fl_avg, flatness_max=fl_max, flatness_left_avg=l_avg, flatness_left_max=l_max,
        flatness_right_avg=r_avg, flatness_right_max=r_max, isometry_max=float(iso.max()),
        crossings=int(sum(crossings.values())), rulings_across_crease=base.rulings_across_crease,
        undefined_rulings=base.undefined_rulings, undefined_at=base.undefined_at,
        crossing_area=float(sum(areas.values())), alpha_min_deg=base.alpha_min_deg,
        alpha_max_deg=base.alpha_max_deg, faces=mesh.n_faces, vertices=len(mesh.vertices_2d),
        tolerance=tol, collisions=n_coll, creases=tuple(creases),
        gap_max=max([max(g.gaps) for g in geos], default=0.0))
