"""Repair state and the per-tip split check shared by tests/polygons/test_repair.py and
property_tests/test_polygon_properties.py (test modules do not import each other).

`region_state_of` runs the kernels the repair starts from; `check_tip_choices`
compares the repair's split choice at every tip with the brute force of
`reference.py`. Both use the repair's internals (`lepp.polygons._repair`: tip
fans, subtree areas, `choose_split`), which have no public name.
"""

import jax.numpy as jnp
import numpy as np

import lepp
import lepp.kernels
import lepp.polygons
import reference as ref
import triangulations as tg
from lepp.polygons import _repair  # internals: tip_fans, subtree_areas, tree_roots, choose_split, delta_areas


def region_state_of(tri: lepp.Triangulation):
    """Kernel outputs the repair starts from, on the padded triangulation, as NumPy arrays."""
    p = tg.padded(tri)
    pts, tris, tw = jnp.asarray(p.points), jnp.asarray(p.triangles), jnp.asarray(p.twins)
    longest = lepp.kernels.longest_edges(pts, tris)
    labels = np.asarray(lepp.kernels.edge_labels(longest, tw))
    reg = lepp.kernels.find_regions(longest, tw, jnp.asarray(p.valid))
    parent = np.asarray(lepp.kernels.region_parents(longest, tw)).astype(np.int64)
    frontier = np.asarray(lepp.kernels.is_frontier(labels)) & np.repeat(np.asarray(p.valid), 3)
    area = np.concatenate([ref.triangle_area_list(tri.points, tri.triangles), np.zeros(p.num_triangles - tri.num_triangles)])
    return tri, p, labels, np.asarray(reg.region), parent, frontier, area


def tip_setup(state):
    tri, p, labels, region, parent, frontier, area = state
    T = tri.num_triangles
    twins = np.asarray(p.twins).astype(np.int64)
    tips, barrier = lepp.polygons.find_tips(p.points, p.triangles, p.twins, frontier)
    fans = _repair.tip_fans(twins, parent, barrier)
    sub = _repair.subtree_areas(parent, area)
    root = _repair.tree_roots(parent, barrier // 3)
    _, inv, cnt = np.unique(root, return_inverse=True, return_counts=True)
    b = cnt[inv]
    fr_real = ref.is_frontier_label(labels[: 3 * T])
    return tri, tips, fans, sub, root, b, fr_real


def check_tip_choices(state, criterion: str) -> int:
    """`choose_split` at every tip of the regions against the brute force; returns the number of tips."""
    tri, tips, fans, sub, root, b, fr_real = tip_setup(state)
    tris = np.asarray(tri.triangles)
    col = _repair.choose_split(fans, np.arange(tips.size), sub, sub[root], b, criterion)
    for i, v in enumerate(tips.tolist()):
        h = fans.half_edges[i, col[i]]
        got = int(tris[h // 3, (h % 3 + 1) % 3])
        if criterion == "middle":
            _, cands = ref.clockwise_candidates(tri.points, tris, fr_real, v)
            assert got == cands[len(cands) // 2]
            continue
        cands, delta, choice = ref.max_area_split(tri.points, tris, fr_real, v, int(b[i]))
        np.testing.assert_allclose(_repair.delta_areas(fans, i, sub, sub[root[i]], int(b[i])), delta, rtol=1e-9, atol=1e-13)
        if got != cands[choice]:  # only a floating-point tie in dA may pick a neighbour
            assert np.isclose(delta[cands.index(got)], delta[choice], rtol=1e-9), (v, cands, delta, got)
    return tips.size
