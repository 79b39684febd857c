"""10^4 generated triangulations per test pass, every standalone property checked (issue 14, item 5).

`scale.run` draws the samples of all eight families (one seeded generator:
seed 0 with `--x64=on`, seed 1 with `--x64=off`, so `make test` checks 2 x
10^4 different triangulations), meshes them as disjoint unions padded to
power-of-two buckets with both repair criteria, and checks every union with
`theory.py` (Section 2, the polygons, Section 3.3 replayed, vertex
counts). Then the generators must have produced what the properties are
about: the floors below. The table of what they produced is printed
(`pytest -s`) and kept in docs/algorithm.md ("Generators").
"""

import jax
import numpy as np

import scale

COUNT = 10_000


def test_ten_thousand_triangulations_follow_the_paper():
    seed = 0 if jax.config.jax_enable_x64 else 1
    bad, stats, seconds = scale.run(COUNT, seed)
    print()
    print(stats.table())
    print(scale.summary(stats))
    print(", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()))
    assert not bad, f"{len(bad)} violations; first:\n" + "\n".join(bad[:10])
    assert len(stats.family) == COUNT

    def share(xs):
        return float(np.mean(np.asarray(xs) > 0))

    # the generators reach what the properties are about (floors well below the shares seen)
    assert np.median(stats.triangles) >= 120 and max(stats.triangles) >= 400
    assert share(stats.tips) >= 0.4, "too few samples with barrier-edge tips"
    assert share(stats.tie) >= 0.1, "too few samples with an exact longest-edge tie"
    assert share(stats.holes) >= 0.08 and share(stats.nonconvex) >= 0.1 and share(stats.constrained) >= 0.15
    assert share(stats.flipped) >= 0.2
    assert share(stats.paper_only_tips) >= 0.3
    # rare paths, reached by the mixture itself (a few per thousand)
    assert sum(np.asarray(stats.tipless_barrier) > 0) >= 5
    assert sum(np.asarray(stats.pinch) > 0) >= 3
    c = stats.counters
    assert c["balanced_checked"] >= 3 and c["tip_cuts"] >= 10_000 and c["middle tip_cuts"] >= 10_000
