"""Batched labelling sharded over several devices: two forced host devices in a subprocess.

`XLA_FLAGS=--xla_force_host_platform_device_count=2` only takes effect before
JAX starts, hence the subprocess. The sharded run must equal the run on one
device and `lepp.analyze` item by item, and its outputs must really live on
both devices.
"""

import os
import socket
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lepp
import lepp.batch

SCRIPT = textwrap.dedent(
    """
    import sys
    import jax
    import numpy as np

    jax.config.update("jax_enable_x64", True)
    sys.path.insert(0, sys.argv[1])
    import lepp
    import lepp.batch
    import triangulations as gen

    devices = jax.devices()
    assert len(devices) == 2, devices
    rng = np.random.default_rng(8)
    items = [lepp.Triangulation.from_points(gen.uniform_points(rng, n)) for n in (20, 80, 150, 33, 90)]
    T, V = lepp.batch.bucket_shapes(items)

    def same(a, b):
        for f in ("longest", "labels", "region", "root", "num_triangles", "num_vertices"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
        np.testing.assert_allclose(a.area, b.area, rtol=1e-13, atol=1e-16)
        np.testing.assert_allclose(a.perimeter, b.perimeter, rtol=1e-13, atol=1e-16)

    for form in ("stack", "union"):
        kw = dict(num_triangles=T, num_points=V) if form == "stack" else {}
        multi = lepp.batch.analyze_batch(items, form=form, **kw)
        single = lepp.batch.analyze_batch(items, form=form, devices=devices[:1], **kw)
        assert len(multi) == len(single) == len(items)
        for a, b in zip(multi, single):
            same(a, b)
        for a, t in zip(multi, items):
            p = t.pad(T, V)
            want = lepp.analyze(p)
            np.testing.assert_array_equal(a.region, np.where(want.region[: t.num_triangles] == T,
                                                             t.num_triangles, want.region[: t.num_triangles]))
            np.testing.assert_allclose(a.area, want.area, rtol=1e-13)

    # the outputs really are split over both devices
    mesh = lepp.batch.batch_mesh()
    batch = lepp.batch.shard_batch(lepp.batch.TriangulationBatch.from_triangulations(items), mesh)
    assert batch.batch_size == 6  # 5 items + 1 filler, a multiple of 2 devices
    assert len(batch.stack.points.sharding.device_set) == 2
    res = lepp.batch.analyze_stack(batch, mesh=mesh)
    assert len(res.area.sharding.device_set) == 2, res.area.sharding
    assert {s.data.shape[0] for s in res.area.addressable_shards} == {3}
    for a, b in zip(batch.split(res), multi):
        same(a, b)

    union = lepp.batch.shard_batch(lepp.batch.TriangulationUnion.from_triangulations(items, num_shards=2), mesh)
    ures = lepp.batch.analyze_union(union, mesh=mesh)
    assert len(ures.arrays.region.sharding.device_set) == 2
    assert len(ures.region_offsets.sharding.device_set) == 2
    for a, b in zip(union.split(ures), multi):
        same(a, b)

    # a batch size that is not a multiple of the devices is refused by the jittable part
    try:
        lepp.batch.analyze_stack(lepp.batch.TriangulationBatch.from_triangulations(items), mesh=mesh)
    except ValueError as e:
        assert "multiple" in str(e)
    else:
        raise AssertionError("expected ValueError")
    print("SHARDING-OK")
    """
)


TESTS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # tests/: the shared helpers


def two_device_env() -> dict:
    """Environment of a CPU-only JAX process with two host devices."""
    env = dict(os.environ)
    env["XLA_FLAGS"] = (env.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2").strip()
    env["JAX_PLATFORMS"] = "cpu"
    return env


def test_two_host_devices_equal_one(tmp_path):
    script = tmp_path / "sharded.py"
    script.write_text(SCRIPT)
    proc = subprocess.run([sys.executable, str(script), TESTS_DIR], env=two_device_env(),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "SHARDING-OK" in proc.stdout


def test_one_device_mesh_in_process():
    """The sharded code path with the devices this process has (one CPU device in the suite)."""
    rng = np.random.default_rng(3)
    items = [lepp.Triangulation.from_points(rng.random((n, 2))) for n in (25, 40)]
    mesh = lepp.batch.batch_mesh()
    batch = lepp.batch.shard_batch(lepp.batch.TriangulationBatch.from_triangulations(items, num_triangles=128,
                                                                          num_points=64), mesh)
    assert batch.batch_size % mesh.size == 0
    out = batch.split(lepp.batch.analyze_stack(batch, mesh=mesh))
    for got, t in zip(out, items):
        want = lepp.analyze(t.pad(128, 64))
        np.testing.assert_array_equal(got.labels, want.labels[: 3 * t.num_triangles])
        np.testing.assert_allclose(got.area, want.area, rtol=1e-12)


WORKER = textwrap.dedent(
    """
    import sys
    import jax
    import numpy as np

    pid, nproc, port, tests_dir = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
    jax.config.update("jax_cpu_collectives_implementation", "gloo")
    jax.distributed.initialize(coordinator_address=f"localhost:{port}", num_processes=nproc,
                               process_id=pid)
    sys.path.insert(0, tests_dir)
    import lepp
    import lepp.batch
    import triangulations as gen

    assert jax.process_count() == nproc and len(jax.devices()) == 2 * nproc
    assert jax.local_device_count() == 2
    rng = np.random.default_rng(100 + pid)  # every process has its own items
    items = [lepp.Triangulation.from_points(gen.uniform_points(rng, n)) for n in (40, 70, 55)]
    mesh = lepp.batch.batch_mesh()  # every device of every process
    # same padded shapes on every process
    batch = lepp.batch.shard_batch(lepp.batch.TriangulationBatch.from_triangulations(
        items, num_triangles=256, num_points=128, batch_size=4), mesh)
    assert batch.stack.points.shape[0] == 4 * nproc and len(batch.stack.points.sharding.device_set) == 4
    res = lepp.batch.analyze_stack(batch, mesh=mesh)
    union = lepp.batch.shard_batch(lepp.batch.TriangulationUnion.from_triangulations(
        items, num_shards=jax.local_device_count(), num_triangles=512, num_points=256), mesh)
    ures = lepp.batch.analyze_union(union, mesh=mesh)
    for out in (batch.split(res), union.split(ures)):
        assert len(out) == len(items)
        for got, t in zip(out, items):
            want = lepp.analyze(t.pad(256, 128))  # one compiled shape for all items
            T = t.num_triangles
            np.testing.assert_array_equal(got.labels, want.labels[: 3 * T])
            np.testing.assert_array_equal(got.region, want.region[:T])
            for f in ("root", "num_triangles", "num_vertices"):
                np.testing.assert_array_equal(getattr(got, f), getattr(want, f), err_msg=f)
            np.testing.assert_allclose(got.area, want.area, rtol=1e-12)
    print(f"PROCESS-{pid}-OK", flush=True)
    jax.distributed.shutdown()
    """
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


@pytest.mark.slow  # ~10 s on a quiet machine, ~30 s on a busy one: run with -m slow
def test_two_processes_with_jax_distributed(tmp_path):
    """Multi-host use on one machine: 2 processes x 2 CPU devices, each with its own items."""
    script = tmp_path / "worker.py"
    script.write_text(WORKER)
    env = two_device_env()
    env["JAX_ENABLE_X64"] = "1"
    port = str(_free_port())
    procs = [subprocess.Popen([sys.executable, str(script), str(i), "2", port, TESTS_DIR], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for i in range(2)]
    outs = []
    try:
        for p in procs:
            outs.append(p.communicate(timeout=600))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    for i, (p, (out, err)) in enumerate(zip(procs, outs)):
        assert p.returncode == 0 and f"PROCESS-{i}-OK" in out, out[-2000:] + err[-4000:]
