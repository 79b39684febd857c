"""Demo on built-in data: label 1000 random points and summarise their terminal-edge regions."""

import numpy as np

import lepp


def main(n: int = 1000, seed: int = 0) -> None:
    points = np.random.default_rng(seed).random((n, 2))
    tri = lepp.Triangulation.from_points(points)
    res = lepp.analyze(tri)
    labels = np.bincount(res.labels, minlength=4)
    print(f"{n} uniform random points in the unit square (seed {seed})")
    print(f"  triangles             {tri.num_triangles}")
    print(f"  terminal-edge regions {res.num_regions}")
    print(f"  half-edges: frontier {labels[0] + labels[3]}, internal {labels[1]}, terminal {labels[2]}")
    print(f"  triangles per region  {res.num_triangles.mean():.2f}")
    print(f"  vertices per region   {res.num_vertices.mean():.2f}")
    print(f"  total area            {res.area.sum():.6f}")
    from figure7 import figure7  # examples/figure7.py: the paper's Figure 7 for the same points

    print(f"  Figure 7              {figure7('demo-out/figure7.png', n, seed)['out']}")


if __name__ == "__main__":
    main()
