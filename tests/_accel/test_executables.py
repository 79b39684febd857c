"""`lepp._accel.jit` and `executable_cache`: executables kept on disk load instead of tracing, and give the same results.

Each case runs in a fresh process (the cache turns on JAX's persistent cache,
a process-wide setting, and the point is what a *new* process does).
"""

import json
import os
import shutil
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent("""
    import json, sys, collections
    import jax, numpy as np
    from jax import monitoring
    import lepp
    from lepp._accel import _executables, executable_cache

    _executables.STORE_CACHE_HITS = sys.argv[3] == "store-hits"

    traces = collections.Counter()
    monitoring.register_event_duration_secs_listener(
        lambda name, secs, **kw: traces.update([name]) if name.endswith("jaxpr_trace_duration") else None)
    folder = executable_cache(sys.argv[1])
    pts = np.random.default_rng(int(sys.argv[2])).random((40, 2))
    m = lepp.mesh(pts)
    mesh_traces = traces["/jax/core/compile/jaxpr_trace_duration"]
    # under a trace, under disable_jit and with keyword arguments the kernels run as jax.jit does
    t = m.triangulation
    longest = lepp.kernels.longest_edges(t.points, t.triangles)
    direct = np.asarray(lepp.kernels.edge_labels(longest, t.twins))
    traced = np.asarray(jax.jit(lambda a, b: lepp.kernels.edge_labels(a, b))(longest, t.twins))
    with jax.disable_jit():
        eager = np.asarray(lepp.kernels.edge_labels(longest, t.twins))
    keyword = np.asarray(lepp.kernels.edge_labels(longest, twins=t.twins))
    same = all(np.array_equal(direct, x) for x in (traced, eager, keyword))
    print(json.dumps({"folder": folder, "traces": mesh_traces,
                      "vertices": m.vertices.tolist(), "offsets": m.offsets.tolist(), "same": same}))
""")


def run(tmp_path, seed=0, mode="", **env):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    env = {**{k: v for k, v in os.environ.items() if not k.startswith("LEPP_")}, **env}
    r = subprocess.run([sys.executable, str(script), str(tmp_path / "cache"), str(seed), mode], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def executables(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(".exe"))


def test_a_second_process_loads_instead_of_tracing_and_gets_the_same_mesh(tmp_path):
    first = run(tmp_path)
    assert first["traces"] > 5 and len(executables(first["folder"])) > 5 and first["same"]
    second = run(tmp_path)
    assert second["folder"] == first["folder"]
    assert second["traces"] < first["traces"] // 3  # the kernels load; what is left are JAX's own small jits
    assert second["vertices"] == first["vertices"] and second["offsets"] == first["offsets"]
    # the same mesh as without any cache
    plain = run(tmp_path, LEPP_NO_COMPILE_CACHE="1")  # (the script turns the cache on itself: same folder)
    assert plain["vertices"] == first["vertices"]


def test_files_of_other_keys_broken_files_and_copies_from_jax_cache(tmp_path):
    first = run(tmp_path)
    folder = first["folder"]
    names = executables(folder)

    def swap():  # every file gets another kernel's contents (that one: garbage)
        one = open(os.path.join(folder, names[0]), "rb").read()
        for name in names[1:]:
            open(os.path.join(folder, name), "wb").write(one)
        open(os.path.join(folder, names[0]), "wb").write(b"not a pickle")

    swap()
    again = run(tmp_path)
    assert again["vertices"] == first["vertices"] and again["offsets"] == first["offsets"]
    # XLA compiled them from JAX's warm cache this time: such copies do not run once serialized, so none is kept
    assert executables(folder) == []
    # ... and if they were kept, their first call fails and they are compiled again (and removed)
    assert run(tmp_path, mode="store-hits")["vertices"] == first["vertices"]
    assert executables(folder) == names
    broken = run(tmp_path)
    assert broken["vertices"] == first["vertices"] and broken["offsets"] == first["offsets"]
    assert executables(folder) == []
    # without JAX's cache they compile and are stored again
    shutil.rmtree(os.path.join(folder, "xla"))
    assert run(tmp_path)["vertices"] == first["vertices"]
    assert executables(folder) == names
