"""Many triangulations at once: padded stacks under `vmap`, disjoint unions, sharding over devices,
and the polygon meshes of many triangulations (`mesh_batch`)."""

from ._batch import (
    BATCH_AXIS,
    RegionArrays,
    TriangulationBatch,
    TriangulationUnion,
    UnionAnalysis,
    analyze_batch,
    analyze_stack,
    analyze_union,
    batch_mesh,
    bucket_shapes,
    shard_batch,
    stack_longest_edges,
)
from ._meshes import MAX_UNION_TRIANGLES, UnionMesh, mesh_batch, mesh_unions

__all__ = [
    "BATCH_AXIS",
    "TriangulationBatch",
    "TriangulationUnion",
    "RegionArrays",
    "UnionAnalysis",
    "bucket_shapes",
    "batch_mesh",
    "shard_batch",
    "stack_longest_edges",
    "analyze_stack",
    "analyze_union",
    "analyze_batch",
    "mesh_batch",
    "mesh_unions",
    "UnionMesh",
    "MAX_UNION_TRIANGLES",
]
