"""Generators of test triangulations: seeded families, and Hypothesis strategies on top of them.

Every family is a plain function `family(rng, n) -> Sample` of a NumPy
generator and a size (about `n` points), so the Hypothesis strategies, the
10^4-triangulation CI run and the soak run (`property_tests/scale.py`) draw
from the same code, and any example replays from `(family, seed, n)`.

Families (`FAMILIES`):

- `uniform`: Delaunay triangulation (Triangle) of uniform points.
- `clustered`: Gaussian clusters plus near-collinear runs (points on a line
  moved by 0, 1e-12 or 1e-7 across it): slivers and near ties.
- `lattice`: exact ties everywhere or almost: Delaunay of integer points,
  equilateral lattices with exactly tied slanted edges (dyadic and
  integer), right-isosceles grids with random diagonals, exact square grids
  (cocircular: Triangle picks the diagonals); vertices renumbered at random
  (ties then break elsewhere).
- `mirrored`: a point set and its mirror image across `x = 0` (with points
  on the axis), or four copies turned by 90 degrees: exactly isosceles
  triangles across the axes.
- `flipped`: any of the point families, then random legal flips (a flip
  keeps both new triangles clearly positive): non-Delaunay, light (at most
  T/4 flips: many barrier-edge tips) or heavy (up to 2T).
- `pslg`: a non-convex star-shaped domain with 0-3 holes and interior points
  (random, or Steiner points from a maximum area), triangulated by
  `lepp.triangulate_pslg` (constrained Delaunay, segments kept as
  constrained edges), sometimes lightly flipped (segments never flip).
- `polygon`: a random simple polygon without interior points, by ear
  clipping (non-Delaunay fans) or constrained Delaunay.
- `cracks`: a Delaunay triangulation with random dangling polylines of its
  edges constrained (regions wrap around their free ends).

Sizes: `sizes()` (Hypothesis) draws 3-250 points, mostly above 60,
`draw_size` (seeded runs) 3-30 a quarter of the time and 30-250 otherwise:
up to about 500 triangles. Triangulations come back unpadded;
pad them with `triangulations.padded` (power-of-two buckets) before meshing
so that kernels compile once per bucket.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

import lepp
import triangulations as tg

seeds = st.integers(0, 2**32 - 1)


@dataclasses.dataclass(frozen=True)
class Sample:
    """A generated triangulation and how it was made.

    `family` and `kind` (the variant inside the family), `holes` (PSLG
    holes), `nonconvex` (the domain is not convex), `flips` (legal flips
    applied), `tri` (unpadded `lepp.Triangulation`, segments constrained).
    """

    family: str
    kind: str
    tri: lepp.Triangulation
    holes: int = 0
    nonconvex: bool = False
    flips: int = 0


# --- point sets -------------------------------------------------------------


def distinct(pts: np.ndarray) -> np.ndarray:
    """`pts` without repeated rows (first kept, order kept)."""
    _, idx = np.unique(pts, axis=0, return_index=True)
    return pts[np.sort(idx)]


def not_collinear(pts: np.ndarray) -> bool:
    """Exactly (Fractions of the float64 values): some three of `pts` are not collinear."""
    if len(pts) < 3:
        return False
    d = np.asarray(pts, np.float64) - pts[0]
    cross = d[1, 0] * d[:, 1] - d[1, 1] * d[:, 0]
    if np.any(np.abs(cross) > 1e-6 * (np.abs(d).max() ** 2 + 1e-300)):  # far from rounding: certain
        return True
    p = [(Fraction(float(x)), Fraction(float(y))) for x, y in np.asarray(pts).tolist()]
    (x0, y0), (x1, y1) = p[0], p[1]
    return any((x1 - x0) * (y - y0) != (y1 - y0) * (x - x0) for x, y in p[2:])


def near_collinear_runs(rng: np.random.Generator, runs: int, per_run: int) -> np.ndarray:
    """`runs` lines of `per_run` points each, moved across their line by 0, 1e-12 or 1e-7."""
    out = []
    for _ in range(runs):
        a, b = rng.random(2), rng.random(2)
        s = np.sort(rng.random(per_run))
        normal = np.array([a[1] - b[1], b[0] - a[0]])
        off = rng.choice([0.0, 1e-12, 1e-7]) * rng.standard_normal(per_run)
        out.append(a + s[:, None] * (b - a) + off[:, None] * normal)
    return np.concatenate(out) if out else np.zeros((0, 2))


def clustered_with_runs(rng: np.random.Generator, n: int) -> np.ndarray:
    """Clusters (`tg.clustered_points`) plus near-collinear runs: about `n` points."""
    k = int(rng.integers(0, 4))
    per = max(3, n // 6)
    pts = tg.clustered_points(rng, max(4, n - k * per), clusters=int(rng.integers(1, 7)),
                              spread=float(rng.choice([0.005, 0.03, 0.1])))
    return distinct(np.concatenate([pts, near_collinear_runs(rng, k, per)]))


# --- lattices (exact ties) --------------------------------------------------


def int_hex_lattice(n: int, m: int | None = None):
    """`tg.hex_lattice`'s triangles on integer points `(2i + j, 2j)`: edges of squared length 4, 5, 5 (exact ties)."""
    _, tris = tg.hex_lattice(n, m)
    v = np.arange(n * (n if m is None else m))
    i, j = v % n, v // n
    return np.stack([2 * i + j, 2 * j], axis=1).astype(np.float64), tris


def relabel(pts: np.ndarray, tris: np.ndarray, rng: np.random.Generator):
    """The same triangulation with the vertices renumbered at random (ties then break elsewhere)."""
    sigma = rng.permutation(len(pts))
    out = np.empty_like(pts)
    out[sigma] = pts
    return out, sigma[tris]


def lattice(rng: np.random.Generator, n: int, kind: str | None = None):
    """`(kind, points, triangles)` of an exact-tie lattice of about `n` points (module docs)."""
    kind = kind or str(rng.choice(["integer", "hex", "int-hex", "right-isosceles", "square"]))
    side = max(2, int(round(np.sqrt(max(n, 4)))))
    if kind == "integer":
        pts, tris = tg.delaunay(tg.integer_points(rng, max(n, 4), size=int(rng.integers(4, 17))))
    elif kind == "hex":
        pts, tris = tg.hex_lattice(max(side, 3), max(2, int(rng.integers(2, side + 2))), exact_ties=True)
    elif kind == "int-hex":
        pts, tris = int_hex_lattice(max(side, 3), max(2, int(rng.integers(2, side + 2))))
    elif kind == "right-isosceles":
        pts, tris = tg.structured_grid(side, str(rng.choice(["same", "alternate", "random"])), rng)
    else:  # exact grid: every square's four corners cocircular
        pts, tris = tg.delaunay(tg.jittered_grid_points(rng, max(n, 4), jitter=0.0))
    pts, tris = relabel(pts, tris, rng)
    return kind, pts, tris


def mirrored_points(rng: np.random.Generator, n: int) -> tuple[str, np.ndarray]:
    """`(kind, points)`: a half-plane point set and its mirror image, or four quarter turns (exact)."""
    kind = str(rng.choice(["mirror", "quarter-turns"]))
    k = max(2, n // (2 if kind == "mirror" else 4))
    base = rng.random((k, 2)) if rng.random() < 0.6 else rng.integers(1, 12, size=(k, 2)) / 8.0
    base[:, 0] += 1.0 / 64  # off the axis
    if kind == "mirror":
        axis = np.stack([np.zeros(max(1, k // 4)), rng.random(max(1, k // 4))], axis=1)
        pts = np.concatenate([base, base * [-1.0, 1.0], axis])
    else:
        pts = np.concatenate([base, base[:, ::-1] * [-1.0, 1.0], -base, base[:, ::-1] * [1.0, -1.0]])
    return kind, distinct(pts)


# --- flips --------------------------------------------------------------------


def _twins(tris: np.ndarray, V: int) -> np.ndarray:
    a = tris.reshape(-1)
    b = np.roll(tris, -1, axis=1).reshape(-1)
    key = a * V + b
    order = np.argsort(key)
    sk = key[order]
    pos = np.minimum(np.searchsorted(sk, b * V + a), sk.size - 1)
    return np.where(sk[pos] == b * V + a, order[pos], -1)


def random_flips(points, triangles, rng: np.random.Generator, num_flips: int, fixed_edges=None,
                 min_area: float = 1e-6) -> tuple[np.ndarray, int]:
    """Up to `num_flips` random legal flips, in rounds of independent edges (vectorised).

    Each round gives every interior edge a random priority and flips the
    edges that beat all other edges of both their triangles, where the two
    new triangles have area above `min_area` times the mean (a strictly
    convex quadrilateral, far from degenerate). `fixed_edges`: `(S, 2)`
    vertex pairs never flipped (PSLG segments). Returns the CCW triangles
    and the number of flips made.
    """
    pts = np.asarray(points, dtype=np.float64)
    tris = np.array(triangles, dtype=np.int64)
    V, T = len(pts), len(tris)
    if T < 2 or num_flips <= 0:
        return tris, 0
    thresh = min_area * float(np.abs(tg.signed_areas(pts, tris)).mean())
    fixed = np.zeros(0, np.int64)
    if fixed_edges is not None and len(fixed_edges):
        f = np.asarray(fixed_edges, np.int64)
        fixed = np.unique(np.minimum(f[:, 0], f[:, 1]) * V + np.maximum(f[:, 0], f[:, 1]))
    done, stalls = 0, 0
    while done < num_flips and stalls < 3:
        tw = _twins(tris, V)
        h = np.flatnonzero(tw > np.arange(3 * T))
        a, b = tris.reshape(-1)[h], np.roll(tris, -1, axis=1).reshape(-1)[h]
        h = h[~np.isin(np.minimum(a, b) * V + np.maximum(a, b), fixed)]
        if not h.size:
            break
        g = tw[h]
        prio = rng.random(h.size)
        best = np.full(T, -1.0)
        np.maximum.at(best, h // 3, prio)
        np.maximum.at(best, g // 3, prio)
        sel = (best[h // 3] == prio) & (best[g // 3] == prio)
        h, g = h[sel], g[sel]
        t1, j = h // 3, h % 3
        t2, k = g // 3, g % 3
        a, b, c = tris[t1, j], tris[t1, (j + 1) % 3], tris[t1, (j + 2) % 3]
        d = tris[t2, (k + 2) % 3]
        ok = (tg.signed_areas(pts, np.stack([a, d, c], 1)) > thresh) & (tg.signed_areas(pts, np.stack([d, b, c], 1)) > thresh)
        idx = np.flatnonzero(ok)[: num_flips - done]
        if not idx.size:
            stalls += 1
            continue
        tris[t1[idx]] = np.stack([a[idx], d[idx], c[idx]], 1)
        tris[t2[idx]] = np.stack([d[idx], b[idx], c[idx]], 1)
        done += idx.size
    return tris, done


# --- domains (PSLGs) ------------------------------------------------------------


def star_outline(rng: np.random.Generator, n: int, irregularity: float, centre=(0.0, 0.0), radius: float = 1.0):
    """`n >= 3` vertices of a simple polygon, CCW, star-shaped around `centre`, radii in `[1 - irr, 1] * radius`.

    Angles are evenly spaced with jitter (gaps at most 1.6 times the mean).
    """
    gap = 2 * np.pi / n
    ang = np.arange(n) * gap + rng.uniform(-0.3, 0.3, n) * gap + rng.random() * 2 * np.pi
    r = radius * (1 - irregularity * rng.random(n))
    return np.stack([centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)], axis=1)


def _inner_radius(poly: np.ndarray, centre) -> float:
    """Distance from `centre` to the nearest edge of `poly` (the disk of that radius is inside)."""
    a, b = poly - centre, np.roll(poly, -1, axis=0) - centre
    d = b - a
    t = np.clip(-(a * d).sum(1) / (d * d).sum(1), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * d).T)))


def is_convex(poly: np.ndarray) -> bool:
    """Whether the CCW polygon `poly` turns left at every vertex."""
    a, b, c = poly, np.roll(poly, -1, axis=0), np.roll(poly, -2, axis=0)
    return bool(np.all(tg.signed_areas(np.concatenate([a, b, c]), np.arange(3 * len(a)).reshape(3, -1).T) > 0))


def inside(query: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of `query` `(n, 2)` against the closed polygon `poly` `(k, 2)`."""
    a, b = poly, np.roll(poly, -1, axis=0)
    qx, qy = query[:, None, 0], query[:, None, 1]
    straddle = (a[None, :, 1] > qy) != (b[None, :, 1] > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[None, :, 0] + (qy - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
    return (np.sum(straddle & (x > qx), axis=1) % 2) == 1


def pslg_domain(rng: np.random.Generator, n: int):
    """A non-convex domain with holes and interior points as a PSLG dict, and its number of holes."""
    irr = float(rng.choice([0.15, 0.4, 0.7]))
    outer = star_outline(rng, int(rng.integers(6, 24)), irr)
    rho = _inner_radius(outer, np.zeros(2))
    holes, hole_pts, discs = [], [], []
    tiny = bool(rng.random() < 0.4)  # holes far smaller than the point spacing: regions wrap around them
    for _ in range(int(rng.integers(0, 4))):
        r = rho * (rng.uniform(0.08, 0.25) if tiny is False else rng.uniform(0.003, 0.03))
        for _ in range(20):  # a centre clear of the outline and of the other holes
            c = rng.uniform(-1, 1, 2) * (0.85 * rho - r)
            if np.hypot(*c) + r < 0.85 * rho and all(np.hypot(*(c - c2)) > r + r2 + 0.02 * rho for c2, r2 in discs):
                discs.append((c, r))
                holes.append(star_outline(rng, int(rng.integers(3, 9)), 0.4, c, r))
                hole_pts.append(c)
                break
    rings = [outer] + holes
    verts = np.concatenate(rings)
    segs, base = [], 0
    for ring in rings:
        k = len(ring)
        segs.append(np.stack([np.arange(k), (np.arange(k) + 1) % k], 1) + base)
        base += k
    pslg = {"vertices": verts, "segments": np.concatenate(segs)}
    if holes:
        pslg["holes"] = np.array(hole_pts)
    steiner = rng.random() < 0.3
    if not steiner:  # interior points inside the outline, clear of the holes
        q = rng.uniform(-1, 1, (3 * n + 10, 2))
        keep = inside(q, outer)
        for c, r in discs:
            keep &= np.hypot(*(q - c).T) > 1.05 * r
        pslg["vertices"] = distinct(np.concatenate([verts, q[keep][:n]]))
    return pslg, len(holes), steiner, outer


# --- the families ------------------------------------------------------------------


def _delaunay_sample(family: str, kind: str, pts: np.ndarray) -> Sample:
    pts = distinct(pts)
    if not not_collinear(pts):
        pts = np.concatenate([pts, [[pts[:, 0].min() - 1.0, pts[:, 1].min() - 1.0], [pts[:, 0].max() + 1.0, pts[:, 1].min() - 2.0]]])
        pts = distinct(pts)
    pts, tris = tg.delaunay(pts)
    return Sample(family, kind, lepp.Triangulation.from_arrays(pts, tris, check_overlap=False))


def uniform(rng, n):
    return _delaunay_sample("uniform", "uniform", tg.uniform_points(rng, max(n, 3)))


def clustered(rng, n):
    return _delaunay_sample("clustered", "clusters+runs", clustered_with_runs(rng, max(n, 4)))


def lattices(rng, n):
    kind, pts, tris = lattice(rng, n)
    return Sample("lattice", kind, lepp.Triangulation.from_arrays(pts, tris, check_overlap=False))


def mirrored(rng, n):
    kind, pts = mirrored_points(rng, max(n, 4))
    s = _delaunay_sample("mirrored", kind, pts)
    return s


def flipped(rng, n):
    base = str(rng.choice(["uniform", "clustered", "lattice", "mirrored"]))
    s = FAMILIES[base](rng, n)
    pts, tris = np.asarray(s.tri.points), np.asarray(s.tri.triangles)
    heavy = rng.random() < 0.3
    k = int(len(tris) * (rng.uniform(0.5, 2.0) if heavy else rng.uniform(0.02, 0.25))) + 1
    tris, done = random_flips(pts, tris, rng, k)
    return Sample("flipped", f"{base}/{'heavy' if heavy else 'light'}", lepp.Triangulation.from_arrays(pts, tris, check_overlap=False), flips=done)


def pslg(rng, n):
    dom, holes, steiner, outer = pslg_domain(rng, max(n, 3))
    if steiner:
        area = float(np.abs(tg.signed_areas(outer, [[0, i, i + 1] for i in range(1, len(outer) - 1)])).sum())
        d = lepp.triangulate_pslg(dom, max_area=area / max(n, 3), min_angle=float(rng.choice([0.0, 20.0, 30.0])) or None)
    else:
        d = lepp.triangulate_pslg(dom)
    tri = d.triangulation
    flips = 0
    if rng.random() < 0.3:
        con = np.asarray(tri.constrained)
        segs = np.stack([np.asarray(tri.triangles).reshape(-1), np.roll(np.asarray(tri.triangles), -1, 1).reshape(-1)], 1)[con]
        tris, flips = random_flips(tri.points, tri.triangles, rng, int(tri.num_triangles * rng.uniform(0.02, 0.25)) + 1, segs)
        tri = lepp.Triangulation.from_arrays(tri.points, tris, check_overlap=False).with_constraints(segs)
    kind = ("steiner" if steiner else "points") + (f"/{holes} holes" if holes else "")
    return Sample("pslg", kind, tri, holes=holes, nonconvex=not is_convex(outer), flips=flips)


def polygon(rng, n):
    poly = tg.star_polygon(rng, max(3, min(n, 80)), irregularity=float(rng.choice([0.0, 0.3, 0.7, 0.95])))
    kind = str(rng.choice(["ear", "cdt"]))
    tris = tg.ear_clipping(poly) if kind == "ear" else tg.polygon_cdt(poly)
    flips = 0
    if rng.random() < 0.3:
        tris, flips = random_flips(poly, tris, rng, len(tris))
    return Sample("polygon", kind, lepp.Triangulation.from_arrays(poly, tris, check_overlap=False), nonconvex=not is_convex(poly), flips=flips)


def cracks(rng, n):
    s = FAMILIES[str(rng.choice(["uniform", "clustered", "lattice"]))](rng, n)
    segs = tg.random_edge_paths(s.tri.triangles, rng, int(rng.integers(1, 7)), int(rng.integers(1, 11)))
    return Sample("cracks", s.kind, s.tri.with_constraints(segs))


FAMILIES = {
    "uniform": uniform,
    "clustered": clustered,
    "lattice": lattices,
    "mirrored": mirrored,
    "flipped": flipped,
    "pslg": pslg,
    "polygon": polygon,
    "cracks": cracks,
}
#: Relative frequency of each family in `mixed` draws.
WEIGHTS = {"uniform": 2, "clustered": 1.5, "lattice": 1.5, "mirrored": 1, "flipped": 2.5, "pslg": 2, "polygon": 0.5,
           "cracks": 0.5}


def draw_size(rng: np.random.Generator) -> int:
    """About 3-30 points a quarter of the time, 30-250 otherwise (as `sizes()`)."""
    return int(rng.integers(3, 31)) if rng.random() < 0.25 else int(rng.integers(30, 251))


def mixed(rng: np.random.Generator, n: int | None = None) -> Sample:
    """One sample of a family drawn with `WEIGHTS`."""
    names = list(WEIGHTS)
    w = np.array([WEIGHTS[k] for k in names], dtype=np.float64)
    fam = names[int(rng.choice(len(names), p=w / w.sum()))]
    return FAMILIES[fam](rng, draw_size(rng) if n is None else n)


def sample(family: str, seed: int, n: int) -> Sample:
    """The sample of `family` for `(seed, n)`: replayable."""
    return FAMILIES[family](np.random.default_rng(seed), n)


def segments(tri: lepp.Triangulation) -> np.ndarray:
    """`(S, 2)` vertex pairs of the constrained half-edges of `tri` (a segment once per side)."""
    t = np.asarray(tri.triangles)
    pairs = np.stack([t.reshape(-1), np.roll(t, -1, axis=1).reshape(-1)], axis=1)
    return pairs[np.asarray(tri.constrained)]


def rebuilt(tri: lepp.Triangulation, points, triangles) -> lepp.Triangulation:
    """`from_arrays(points, triangles)` with the segments of `tri` kept (same vertex ids)."""
    return lepp.Triangulation.from_arrays(points, triangles).with_constraints(segments(tri))


def padded(tri: lepp.Triangulation) -> lepp.Triangulation:
    """`tri` padded to the power-of-two bucket of its triangles, with as many point slots (or the points' bucket).

    One point shape per triangle bucket (a triangulation has at most `T + 2`
    points), so a run over many sizes compiles lepp's kernels once per bucket.
    """
    T = lepp.triangulation.bucket_size(tri.num_triangles)
    return tri.pad(T, max(T, lepp.triangulation.bucket_size(tri.num_points)))


# --- Hypothesis strategies ------------------------------------------------------------


def sizes(max_points: int = 250):
    """3 to `max_points` points, two thirds of the draws above `max_points / 4` (Hypothesis shrinks towards 3)."""
    top = max(3, max_points)
    return st.one_of(st.integers(3, top), st.integers(max(3, top // 4), top), st.integers(max(3, top // 2), top))


def samples(families=tuple(FAMILIES), max_points: int = 250) -> st.SearchStrategy[Sample]:
    """A `Sample` of one of `families`, `(family, seed, size)` drawn by Hypothesis."""
    return st.builds(sample, st.sampled_from(families), seeds, sizes(max_points))


# the older strategies, on the same generators


@st.composite
def small_point_sets(draw, min_points: int = 3, max_points: int = 10) -> np.ndarray:
    """3-10 distinct points on a 1/1024 grid (exact float arithmetic), not all collinear."""
    ij = draw(st.lists(st.tuples(st.integers(0, 1023), st.integers(0, 1023)), min_size=min_points,
                       max_size=max_points, unique=True))
    p = np.array(ij, dtype=np.float64) / 1024.0
    assume(not_collinear(p))
    return p


POINT_KINDS = ("uniform", "clustered", "grid", "integer", "small")


@st.composite
def point_sets(draw, kinds=POINT_KINDS, max_points: int = 200) -> np.ndarray:
    """A point set of one of `kinds` with at most about `max_points` points."""
    kind = draw(st.sampled_from(kinds))
    if kind == "small":
        return draw(small_point_sets())
    rng = np.random.default_rng(draw(seeds))
    n = draw(st.integers(4, max_points))
    if kind == "uniform":
        return tg.uniform_points(rng, n)
    if kind == "clustered":  # no near-collinear runs: reference.py's float checks do not allow for slivers
        return tg.clustered_points(rng, n, clusters=draw(st.integers(1, 6)), spread=draw(st.sampled_from([0.005, 0.03, 0.1])))
    if kind == "grid":
        return tg.jittered_grid_points(rng, n, jitter=draw(st.sampled_from([0.0, 1e-9, 1e-3, 0.2])))
    return tg.integer_points(rng, n, size=draw(st.integers(4, 16)))


@st.composite
def delaunay_triangulations(draw, kinds=POINT_KINDS, max_points: int = 200) -> lepp.Triangulation:
    """Delaunay triangulation (Triangle) of a drawn point set."""
    pts, tris = tg.delaunay(draw(point_sets(kinds, max_points)))
    return lepp.Triangulation.from_arrays(pts, tris)


@st.composite
def flipped_triangulations(draw, kinds=POINT_KINDS, max_points: int = 200) -> lepp.Triangulation:
    """A Delaunay triangulation after random legal flips (up to 2T)."""
    pts, tris = tg.delaunay(draw(point_sets(kinds, max_points)))
    rng = np.random.default_rng(draw(seeds))
    tris, _ = random_flips(pts, tris, rng, int(draw(st.floats(0.2, 2.0)) * len(tris)))
    return lepp.Triangulation.from_arrays(pts, tris)


@st.composite
def polygon_triangulations(draw, max_vertices: int = 60, flip: bool | None = None) -> lepp.Triangulation:
    """Triangulation of a random simple polygon (ear clipping or constrained Delaunay), maybe flipped."""
    rng = np.random.default_rng(draw(seeds))
    poly = tg.star_polygon(rng, draw(st.integers(3, max_vertices)), irregularity=draw(st.sampled_from([0.0, 0.3, 0.7, 0.95])))
    tris = tg.ear_clipping(poly) if draw(st.booleans()) else tg.polygon_cdt(poly)
    if flip if flip is not None else draw(st.booleans()):
        tris, _ = random_flips(poly, tris, rng, 2 * len(tris))
    return lepp.Triangulation.from_arrays(poly, tris)


def triangulations(max_points: int = 200) -> st.SearchStrategy[lepp.Triangulation]:
    """Any family (`samples`), as its `Triangulation`."""
    return samples(max_points=max_points).map(lambda s: s.tri)


@st.composite
def lightly_flipped_triangulations(draw, kinds=("uniform", "clustered"), min_points: int = 60, max_points: int = 250) -> lepp.Triangulation:
    """Delaunay after a few random flips (at most T/4): many barrier-edge tips (heavy flipping leaves few)."""
    pts = draw(point_sets(kinds, max_points))
    assume(len(pts) >= min_points)
    pts, tris = tg.delaunay(pts)
    rng = np.random.default_rng(draw(seeds))
    tris, _ = random_flips(pts, tris, rng, int(draw(st.floats(0.0, 0.25)) * len(tris)))
    return lepp.Triangulation.from_arrays(pts, tris)


@st.composite
def constrained_triangulations(draw, max_points: int = 200) -> lepp.Triangulation:
    """A Delaunay triangulation with random dangling polylines of its edges constrained (cracks)."""
    pts, tris = tg.delaunay(draw(point_sets(("uniform", "clustered", "integer"), max_points)))
    rng = np.random.default_rng(draw(seeds))
    segs = tg.random_edge_paths(tris, rng, draw(st.integers(1, 6)), draw(st.integers(1, 10)))
    return lepp.Triangulation.from_arrays(pts, tris).with_constraints(segs)
