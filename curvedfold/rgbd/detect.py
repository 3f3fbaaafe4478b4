"""Finding and naming the dots of the pattern in a colour image (thesis 5.1.3).

1. Blobs per colour: after a local contrast normalisation (the paper around each pixel
   brought to one white, so that dim light does not sink the dots below the thresholds),
   the channel's excess over the larger of the other two
   (printed red, green and blue stand out; white paper, grey creases and a dark
   background do not) is binarised at several thresholds; connected components in
   an area range and compact enough are kept; the components of one dot at several
   thresholds are merged into one dot (its intensity-weighted centre), and a place
   claimed by two colours keeps the stronger.
2. Windows: around each dot the two grid directions are taken from its nearest
   neighbours; the 3 x 3 dots predicted along them, when all found, give a colour
   window, which is looked up in the pattern in its four rotations.
3. Outliers: a blob's naming is kept only where two windows name it alike
   (figure 5-6 (b)), so a lone window with a stray blob of another surface in a
   corner names nothing; a blob named alike twice in two ways, or a pattern dot
   given to two blobs, is dropped.
4. Growing: from the named dots, each unnamed grid neighbour is predicted by a
   local affine map of the named dots around it and taken when a blob of the
   pattern's colour lies within a fraction of the local pitch and no other blob
   is as close, and the blob's own nearest neighbour is not much closer than the
   local pitch (a dot of a fold seen edge-on, behind, is), and more straight lines
   of named neighbours confirm the place than contradict it, and its ellipse is
   like a named neighbour's (figure 5-6 (c));
   repeated until nothing changes.
5. Checking: a named dot that more straight lines of named grid neighbours
   contradict than confirm is unnamed and barred, and so is one whose neighbours in the
   image are mostly named as dots far from it on the grid; the growing runs again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .pattern import DotPattern

__all__ = ["Blobs", "Identified", "detect_blobs", "identify"]


@dataclass(frozen=True, eq=False)
class Blobs:
    """Detected dots: centre ``xy (n, 2)`` (pixels), ``colour (n,)`` (0 red, 1 green, 2 blue),
    ``area (n,)`` pixels, ``strength (n,)`` (summed colour excess), ``moments (n, 3)``
    (the weighted second moments xx, xy, yy: the dot's ellipse in the image)."""

    xy: np.ndarray
    colour: np.ndarray
    area: np.ndarray
    strength: np.ndarray
    moments: np.ndarray

    def __len__(self) -> int:
        return len(self.xy)

    def select(self, keep) -> "Blobs":
        return Blobs(self.xy[keep], self.colour[keep], self.area[keep], self.strength[keep],
                     self.moments[keep])

    def alike(self, i: int, j) -> np.ndarray:
        """Whether blob ``i``'s ellipse is within 35 % of blobs ``j``'s (same surface, about)."""
        a, b = self.moments[i], self.moments[np.atleast_1d(j)]
        w = np.array([1.0, 2.0, 1.0])  # xy counts twice in the matrix norm
        diff = np.sqrt((w * (a - b) ** 2).sum(-1))
        size = np.maximum(np.sqrt((w * a ** 2).sum()), np.sqrt((w * b ** 2).sum(-1)))
        return diff < 0.35 * size


@dataclass(frozen=True, eq=False)
class Identified:
    """Pattern names of blobs: ``row``, ``col (n,)`` of each blob, -1 where unnamed;
    ``seeded (n,)`` the blob was named by a window, not by growing."""

    blobs: Blobs
    row: np.ndarray
    col: np.ndarray
    seeded: np.ndarray

    @property
    def named(self) -> np.ndarray:
        return np.flatnonzero(self.row >= 0)

    def grid(self, shape) -> np.ndarray:
        """Blob index per pattern dot, ``(R, C)``, -1 where not found."""
        g = np.full(shape, -1, dtype=np.int64)
        i = self.named
        g[self.row[i], self.col[i]] = i
        return g


def normalised(img: np.ndarray, *, white: float = 230.0, radius_px: int = 25, max_gain: float = 4.0) -> np.ndarray:
    """Local contrast normalisation: each pixel scaled so that the paper around it (the
    brightest channel's local maximum within ``radius_px``, smoothed) is ``white``, by at
    most ``max_gain`` (a dark background stays dark): dim or unevenly lit captures then
    meet the same thresholds as bright ones."""
    import cv2

    bright = img.max(axis=2)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius_px + 1, 2 * radius_px + 1))
    local = cv2.dilate(bright, k)
    local = cv2.GaussianBlur(local, (0, 0), radius_px / 2)
    gain = np.clip(white / np.maximum(local, 1.0), 1.0, max_gain)
    return img * gain[..., None]


def detect_blobs(rgb: np.ndarray, *, thresholds=(28.0, 45.0, 70.0), area=(6, 4000),
                 min_fill: float = 0.45, max_elongation: float = 3.0, normalise: bool = True) -> Blobs:
    """Coloured dots in an RGB image ``(H, W, 3) uint8``.

    ``normalise``: first scale the image by :func:`normalised` (local contrast), so that the
    colour-excess thresholds hold in dim light too.

    ``area`` is the accepted range of a component's pixel count; ``min_fill`` the least
    ratio of its area to its bounding box's (a disc fills 0.785, a thin line far less);
    ``max_elongation`` the largest ratio of its principal axes (a dot seen at 70 degrees
    from its normal is 2.9 times longer than wide; flatter ones sit on a fold seen
    edge-on, where their centres are biased and their neighbours misleading).
    """
    import cv2

    img = np.asarray(rgb, dtype=np.float32)
    if normalise:
        img = normalised(img)
    found = []
    lowest = min(thresholds)
    for c in range(3):
        others = np.maximum(img[..., (c + 1) % 3], img[..., (c + 2) % 3])
        full = img[..., c] - others
        # work on the box that holds this colour at all
        rows_, cols_ = np.flatnonzero((full > lowest).any(axis=1)), np.flatnonzero((full > lowest).any(axis=0))
        if rows_.size == 0:
            continue
        r0, c0 = rows_[0], cols_[0]
        excess = np.clip(full[r0:rows_[-1] + 1, c0:cols_[-1] + 1], 0, None)
        per_level = []
        for level in sorted(thresholds):
            mask = (excess > level).astype(np.uint8)
            n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
            a = stats[1:, cv2.CC_STAT_AREA]
            box = stats[1:, cv2.CC_STAT_WIDTH] * stats[1:, cv2.CC_STAT_HEIGHT]
            ok = np.flatnonzero((a >= area[0]) & (a <= area[1]) & (a >= min_fill * box)) + 1
            if ok.size == 0:
                continue
            lab = labels.ravel()
            w = excess.ravel()
            lut = np.full(n, -1, dtype=np.int64)
            lut[ok] = np.arange(len(ok))
            idx = lut[lab]
            sel = idx >= 0
            idx = idx[sel]
            ys, xs = np.divmod(np.flatnonzero(sel), excess.shape[1])
            ys, xs = ys + r0, xs + c0
            ws = w[sel]
            sw = np.bincount(idx, ws, len(ok))
            cx = np.bincount(idx, ws * xs, len(ok)) / sw
            cy = np.bincount(idx, ws * ys, len(ok)) / sw
            dx, dy = xs - cx[idx], ys - cy[idx]
            sxx = np.bincount(idx, ws * dx * dx, len(ok)) / sw
            syy = np.bincount(idx, ws * dy * dy, len(ok)) / sw
            sxy = np.bincount(idx, ws * dx * dy, len(ok)) / sw
            half = np.sqrt(((sxx - syy) / 2) ** 2 + sxy ** 2)
            lo_, hi_ = (sxx + syy) / 2 - half, (sxx + syy) / 2 + half
            elongation = np.sqrt(hi_ / np.maximum(lo_, 1e-3))
            round_ = elongation <= max_elongation
            per_level.append(np.c_[cx, cy, stats[ok, cv2.CC_STAT_AREA], sw, sxx, sxy, syy][round_])
        if per_level:
            found.append((c, _merge_levels(per_level)))
    if not found:
        return Blobs(np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0),
                     np.zeros((0, 3)))
    xy = np.concatenate([f[:, :2] for _, f in found])
    colour = np.concatenate([np.full(len(f), c) for c, f in found])
    areas = np.concatenate([f[:, 2] for _, f in found])
    strength = np.concatenate([f[:, 3] for _, f in found])
    moments = np.concatenate([f[:, 4:7] for _, f in found])
    return _resolve_colours(Blobs(xy, colour, areas, strength, moments))


def _merge_levels(levels: list[np.ndarray]) -> np.ndarray:
    """One row per dot from the components of several thresholds: the lowest threshold's
    component (the whole dot), unless a higher one splits it (then the parts)."""
    rows = levels[0]
    for nxt in levels[1:]:
        tree = cKDTree(nxt[:, :2])
        keep = []
        near = tree.query_ball_point(rows[:, :2], r=np.sqrt(rows[:, 2] / np.pi) + 1.0)
        taken = np.zeros(len(nxt), dtype=bool)
        for i, hits in enumerate(near):
            if len(hits) > 1:       # the lower threshold merged touching dots
                keep.extend(nxt[hits])
                taken[hits] = True
            else:
                keep.append(rows[i])
                taken[hits] = True
        keep.extend(nxt[~taken])     # dots only the higher threshold separates
        rows = np.array(keep)
    return rows


def _resolve_colours(blobs: Blobs) -> Blobs:
    """Where blobs of different colours overlap, keep the strongest."""
    if len(blobs) < 2:
        return blobs
    radius = np.sqrt(blobs.area / np.pi)
    tree = cKDTree(blobs.xy)
    pairs = tree.query_pairs(r=float(2 * radius.max()), output_type="ndarray")
    d = np.linalg.norm(blobs.xy[pairs[:, 0]] - blobs.xy[pairs[:, 1]], axis=1)
    overlap = pairs[d < radius[pairs[:, 0]] + radius[pairs[:, 1]]]
    drop = np.zeros(len(blobs), dtype=bool)
    weaker = np.where(blobs.strength[overlap[:, 0]] < blobs.strength[overlap[:, 1]], overlap[:, 0], overlap[:, 1])
    drop[weaker] = True
    return blobs.select(~drop)


# -- naming --------------------------------------------------------------------------------
def _bases(xy: np.ndarray, tree: cKDTree, spacing: float):
    """Candidate grid directions per blob: lists of ``(a, b)``, right-handed in the image.

    ``a`` runs over the nearest three neighbours and ``b`` over the neighbours not
    parallel to it, nearest first: under strong perspective or shear a diagonal of the
    grid can be nearer than a side, so the first pair need not be the grid's.
    """
    k = min(9, len(xy))
    dist, idx = tree.query(xy, k=k)
    out = []
    for i in range(len(xy)):
        ok = (dist[i, 1:] < 2.5 * spacing) & np.isfinite(dist[i, 1:])
        vec = xy[idx[i, 1:][ok]] - xy[i]
        pairs = []
        for ia, a in enumerate(vec[:3]):
            la = np.linalg.norm(a)
            for b in vec:
                lb = np.linalg.norm(b)
                if abs(a @ b) / (la * lb) < 0.7 and lb < 2.0 * la and la < 2.0 * lb:
                    pairs.append((a, b if a[0] * b[1] - a[1] * b[0] > 0 else -b))
        out.append(pairs)
    return out


def _match(blobs, index, j):
    """The namings of a window of blobs ``j (9,)`` that the pattern holds (its four rotations)."""
    if j is None:
        return []
    out = []
    # the image is the sheet seen from its printed side: window rows run against the
    # pattern's rows, so flip, then try the four rotations
    w, ids = blobs.colour[j].reshape(3, 3)[::-1], j.reshape(3, 3)[::-1]
    for _ in range(4):
        code = 0
        for digit in w.ravel():
            code = code * 3 + int(digit)
        if code in index:
            r, c = index[code]
            pr, pc = np.mgrid[r - 1:r + 2, c - 1:c + 2]
            out.append((ids.ravel().copy(), pr.ravel(), pc.ravel()))
        w, ids = np.rot90(w), np.rot90(ids)
    return out


def _window_blobs_all(xy, tree, centre, a, b, tol) -> np.ndarray:
    """The 3 x 3 blobs around blobs ``centre (n,)`` along directions ``a, b (n, 2)``:
    ``(n, 9)`` blob indices (row-major, rows along ``b``), -1 rows where there is none.

    Stepping out from the centre so that perspective and curvature may change the
    spacing: the four edge neighbours from the axes, each corner from its two edge
    neighbours. None when one is missing (farther than ``tol`` of the step), two
    coincide, or the two steps along a row or column of the window differ by more
    than 1.35 times or 20 degrees (a fold between them hides or squeezes a row of
    dots)."""
    n = len(centre)
    out = np.full((n, 9), -1, dtype=np.int64)
    if n == 0:
        return out
    p0 = xy[centre]
    found = {(0, 0): centre}
    ok = np.ones(n, dtype=bool)
    for u, v in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        step = v * a + u * b
        d, j = tree.query(p0 + step)
        ok &= d <= tol * np.linalg.norm(step, axis=1)
        found[u, v] = j
    for u in (1, -1):
        for v in (1, -1):
            pe, pf = xy[found[0, v]], xy[found[u, 0]]
            d, j = tree.query(pe + pf - p0)
            ok &= d <= tol * np.minimum(np.linalg.norm(pe - p0, axis=1), np.linalg.norm(pf - p0, axis=1))
            found[u, v] = j
    j = np.stack([found[u, v] for u in (-1, 0, 1) for v in (-1, 0, 1)], axis=1)
    srt = np.sort(j, axis=1)
    ok &= np.all(srt[:, 1:] != srt[:, :-1], axis=1)
    g = xy[j].reshape(n, 3, 3, 2)
    for first, second in ((g[:, :, 1] - g[:, :, 0], g[:, :, 2] - g[:, :, 1]),
                          (g[:, 1] - g[:, 0], g[:, 2] - g[:, 1])):
        l1, l2 = np.linalg.norm(first, axis=-1), np.linalg.norm(second, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            cos = np.einsum("nij,nij->ni", first, second) / (l1 * l2)
        ok &= np.all((l1 <= 1.35 * l2) & (l2 <= 1.35 * l1) & (cos >= np.cos(np.radians(20))), axis=1)
    out[ok] = j[ok]
    return out


def _windows(blobs: Blobs, pattern: DotPattern, tree: cKDTree, spacing: float, tol: float):
    """Named windows: list of ``(blob indices (9,), rows (9,), cols (9,))``.

    All candidate grid directions of all blobs are tried at once; each blob keeps the
    first (in :func:`_bases`' order) whose window the pattern holds."""
    bases = _bases(blobs.xy, tree, spacing)
    index = pattern.window_index
    owner = np.array([i for i, pairs in enumerate(bases) for _ in pairs], dtype=np.int64)
    a = np.array([p[0] for pairs in bases for p in pairs]).reshape(-1, 2)
    b = np.array([p[1] for pairs in bases for p in pairs]).reshape(-1, 2)
    windows = _window_blobs_all(blobs.xy, tree, owner, a, b, tol)
    out = []
    done = np.zeros(len(bases), dtype=bool)
    for i, j in zip(owner, windows):  # candidates in order of preference per blob
        if done[i] or j[0] < 0:
            continue
        found = _match(blobs, index, j)
        if found:
            out.extend(found)
            done[i] = True
    return out


def identify(blobs: Blobs, pattern: DotPattern, *, tol: float = 0.4, grow_tol: float = 0.3) -> Identified:
    """Name blobs by the pattern: windows, outlier removal, growing (module docstring)."""
    n = len(blobs)
    row = np.full(n, -1, dtype=np.int64)
    col = np.full(n, -1, dtype=np.int64)
    seeded = np.zeros(n, dtype=bool)
    if n < 9:
        return Identified(blobs, row, col, seeded)
    tree = cKDTree(blobs.xy)
    spacing = float(np.median(tree.query(blobs.xy, k=2)[0][:, 1]))
    windows = _windows(blobs, pattern, tree, spacing, tol)
    # votes: blob -> {(r, c): windows}
    label_of = {}
    for w, (ids, pr, pc) in enumerate(windows):
        for b, r, c in zip(ids, pr, pc):
            label_of.setdefault(int(b), {}).setdefault((int(r), int(c)), []).append(w)
    named = {}
    for b, labels in label_of.items():
        agreed = [lab for lab, ws in labels.items() if len(ws) > 1]
        if len(agreed) == 1:
            named[b] = agreed[0]
    # a pattern dot claimed by two blobs names neither
    owners = {}
    for b, lab in named.items():
        owners.setdefault(lab, []).append(b)
    for lab, bs in owners.items():
        if len(bs) > 1:
            for b in bs:
                named.pop(b)
    for b, (r, c) in named.items():
        row[b], col[b], seeded[b] = r, c, True
    barred = np.zeros(n, dtype=bool)
    for _ in range(3):
        row, col = _grow(blobs, pattern, tree, row, col, grow_tol, barred)
        bad = _inconsistent(blobs.xy, row, col, pattern.shape) | _strangers(blobs.xy, row, col)
        if not bad.any():
            break
        row[bad], col[bad], seeded[bad], barred[bad] = -1, -1, False, True
    return Identified(blobs, row, col, seeded)


def _shift(g, dr, dc):
    """``out[r, c] = g[r + dr, c + dc]``, NaN outside."""
    out = np.full_like(g, np.nan)
    rows, cols = g.shape[:2]
    rs, re = max(0, -dr), min(rows, rows - dr)
    cs, ce = max(0, -dc), min(cols, cols - dc)
    out[rs:re, cs:ce] = g[rs + dr:re + dr, cs + dc:ce + dc]
    return out


def _inconsistent(xy, row, col, shape, tol: float = 0.3) -> np.ndarray:
    """Named blobs that more straight lines of named neighbours contradict than confirm.

    Each line is either the two neighbours on opposite sides (the dot near their
    midpoint) or two neighbours in a row on one side (the dot one step further), in
    the four grid and the four diagonal directions; a line confirms when the dot lies
    within ``tol`` of the step length of its prediction.
    """
    g = np.full((*shape, 2), np.nan)
    named = np.flatnonzero(row >= 0)
    g[row[named], col[named]] = xy[named]
    yes = np.zeros(shape, dtype=int)
    no = np.zeros(shape, dtype=int)
    for k, (dr, dc) in enumerate(_DIRECTIONS):
        p1, p2 = _shift(g, dr, dc), _shift(g, 2 * dr, 2 * dc)
        lines = [(2 * p1 - p2, np.linalg.norm(p1 - p2, axis=-1))]
        if k < 4:
            q = _shift(g, -dr, -dc)
            lines.append(((p1 + q) / 2, np.linalg.norm(p1 - q, axis=-1) / 2))
        for pred, step in lines:
            err = np.linalg.norm(g - pred, axis=-1)
            ok = np.isfinite(err)
            yes += ok & (err <= tol * step)
            no += ok & (err > tol * step)
    bad_grid = (no > yes) & (no >= 2)
    bad = np.zeros(len(xy), dtype=bool)
    bad[named] = bad_grid[row[named], col[named]]
    return bad


def _strangers(xy, row, col, *, reach: float = 1.6, far: int = 2) -> np.ndarray:
    """Named blobs among strangers: more of the named blobs next to it in the image (within
    ``reach`` times its distance to the nearest) carry names more than ``far`` grid steps
    from its own than within them, and at least two do. A blob of one part of the sheet
    named as a dot of another (a window of the sheet's edge, where unprinted dots leave
    holes, matching elsewhere by chance) has no line of named grid neighbours to contradict
    it, but its neighbours in the image say where it is; at a fold seen edge-on, a dot's
    own neighbours on the sheet stay as near as the other side's."""
    named = np.flatnonzero(row >= 0)
    bad = np.zeros(len(xy), dtype=bool)
    if len(named) < 3:
        return bad
    tree = cKDTree(xy[named])
    d, j = tree.query(xy[named], k=min(9, len(named)))
    near = (d <= reach * d[:, 1:2]) & (np.arange(d.shape[1]) > 0)
    steps = np.maximum(np.abs(row[named][j] - row[named][:, None]), np.abs(col[named][j] - col[named][:, None]))
    yes = (near & (steps <= far)).sum(axis=1)
    no = (near & (steps > far)).sum(axis=1)
    bad[named] = (no > yes) & (no >= 2)
    return bad


def _grow(blobs, pattern, tree, row, col, tol, barred):
    rows, cols = pattern.shape
    spacing = tree.query(blobs.xy, k=2)[0][:, 1]
    grid = np.full((rows, cols), -1, dtype=np.int64)
    named = np.flatnonzero(row >= 0)
    grid[row[named], col[named]] = named
    steps = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
    changed = True
    while changed:
        changed = False
        frontier = set()
        for r, c in zip(*np.nonzero(grid >= 0)):
            for dr, dc in steps:
                rr, cc = r + dr, c + dc
                if 0 <= rr < rows and 0 <= cc < cols and grid[rr, cc] < 0:
                    frontier.add((rr, cc))
        for rr, cc in sorted(frontier):
            coef = _predict(grid, blobs.xy, rr, cc)
            if coef is None:
                continue
            pred = coef[2]
            pitch = min(np.linalg.norm(coef[0]), np.linalg.norm(coef[1]))
            d, j = tree.query(pred, k=2)
            if (d[0] > tol * pitch or row[j[0]] >= 0 or barred[j[0]]
                    or blobs.colour[j[0]] != pattern.colours[rr, cc]):
                continue
            if d[1] < 1.5 * d[0] + 0.1 * pitch and blobs.colour[j[1]] == pattern.colours[rr, cc]:
                continue  # ambiguous
            if spacing[j[0]] < 0.7 * pitch:
                continue  # the blob's own neighbours are closer than this grid's: another surface
            yes, no = _line_votes(grid, blobs.xy, rr, cc, blobs.xy[j[0]])
            if yes == 0 or no >= yes:
                continue
            if not _neighbours_agree(blobs, pattern, tree, row, col, rr, cc, blobs.xy[j[0]], coef, tol):
                continue
            near = grid[max(rr - 1, 0):rr + 2, max(cc - 1, 0):cc + 2]
            if not blobs.alike(j[0], near[near >= 0]).any():
                continue  # shaped unlike every named neighbour: another part of the sheet
            grid[rr, cc] = j[0]
            row[j[0]], col[j[0]] = rr, cc
            changed = True
    return row, col


_DIRECTIONS = [(0, 1), (1, 0), (1, 1), (1, -1), (0, -1), (-1, 0), (-1, -1), (-1, 1)]


def _line_votes(grid, xy, r, c, at, tol: float = 0.3):
    """How many straight lines of named neighbours put pattern dot (r, c) at ``at``, and
    how many elsewhere (the lines of :func:`_inconsistent`, for one dot)."""
    rows, cols = grid.shape

    def pos(rr, cc):
        if 0 <= rr < rows and 0 <= cc < cols and grid[rr, cc] >= 0:
            return xy[grid[rr, cc]]
        return None

    yes = no = 0
    for k, (dr, dc) in enumerate(_DIRECTIONS):
        p1, p2 = pos(r + dr, c + dc), pos(r + 2 * dr, c + 2 * dc)
        lines = []
        if p1 is not None and p2 is not None:
            lines.append((2 * p1 - p2, np.linalg.norm(p1 - p2)))
        q = pos(r - dr, c - dc)
        if k < 4 and p1 is not None and q is not None:
            lines.append(((p1 + q) / 2, np.linalg.norm(p1 - q) / 2))
        for pred, step in lines:
            if np.linalg.norm(at - pred) <= tol * step:
                yes += 1
            else:
                no += 1
    return yes, no


def _predict(grid, xy, r, c):
    """Affine map ``(3, 2)`` from pattern steps ``(dc, dr, 1)`` around dot (r, c) to the image,
    fitted to the named dots within two grid steps (nearer ones weighted more); None
    with fewer than three named or all in a line."""
    rows, cols = grid.shape
    r0, r1, c0, c1 = max(r - 2, 0), min(r + 3, rows), max(c - 2, 0), min(c + 3, cols)
    sub = grid[r0:r1, c0:c1]
    rr, cc = np.nonzero(sub >= 0)
    if len(rr) < 3:
        return None
    pr, pc = rr + r0, cc + c0
    a = np.c_[pc - c, pr - r, np.ones(len(pr))].astype(float)
    if np.linalg.matrix_rank(a[:, :2] - a[:, :2].mean(0)) < 2:
        return None
    w = 1.0 / (np.abs(pr - r) + np.abs(pc - c))
    return np.linalg.lstsq(a * w[:, None], xy[sub[rr, cc]] * w[:, None], rcond=None)[0]


def _neighbours_agree(blobs, pattern, tree, row, col, r, c, at, coef, tol) -> bool:
    """Whether the blobs around ``at`` fit pattern dot (r, c): no blob at a neighbour's
    predicted place is named as another dot, and fewer there have a wrong colour than
    the right one."""
    rows, cols = pattern.shape
    right = wrong = 0
    for u in (-1, 0, 1):
        for v in (-1, 0, 1):
            if (u, v) == (0, 0):
                continue
            step = v * coef[0] + u * coef[1]
            d, j = tree.query(at + step)
            if d > tol * np.linalg.norm(step):
                continue
            rr, cc = r + u, c + v
            inside = 0 <= rr < rows and 0 <= cc < cols
            if row[j] >= 0:
                if (row[j], col[j]) != (rr, cc):
                    return False
                continue
            if inside and blobs.colour[j] == pattern.colours[rr, cc]:
                right += 1
            else:
                wrong += 1
    return wrong <= right
