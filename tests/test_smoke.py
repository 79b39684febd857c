import numpy as np

import lepp
import reference as ref


def test_random_points_match_reference():
    pts = np.random.default_rng(3).random((300, 2))
    tri = lepp.Triangulation.from_points(pts)
    res = lepp.analyze(tri)
    lab = ref.labels(tri.points, tri.triangles)
    np.testing.assert_array_equal(res.labels, lab)
    np.testing.assert_array_equal(ref.canonical(res.region), ref.canonical(ref.regions(tri.points, tri.triangles)))
