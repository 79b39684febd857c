"""Atomic outputs (`lepp.io._atomic`): staged unnamed, committed whole, nothing ever left behind.

The kill loops run a child process that loads `_atomic.py` by its path (the
module uses the standard library only), so that each of the 20 children per
signal starts in milliseconds instead of importing JAX.
"""

import os
import random
import signal
import stat
import subprocess
import sys
import time

import pytest

import lepp
from lepp.io import _atomic  # internals: _O_TMPFILE, _link, _no_link_devices, _signals_held

pytestmark = pytest.mark.skipif(not hasattr(os, "O_TMPFILE") or not os.path.isdir("/proc/self/fd"),
                                reason="Linux only (O_TMPFILE, /proc)")


def listing(folder):
    return sorted(os.listdir(folder))


def write(path, data):
    lepp.io.commit_files([lepp.io.stage_file(path, data)])


def test_new_and_existing_targets(tmp_path):
    target = tmp_path / "out.off"
    staged = lepp.io.stage_file(target, [b"new ", b"file\n"])
    assert staged.name is None  # unnamed: no directory lists it
    assert listing(tmp_path) == []
    lepp.io.commit_file(staged)
    assert target.read_bytes() == b"new file\n" and listing(tmp_path) == ["out.off"]
    os.chmod(target, 0o640)
    staged = lepp.io.stage_file(target, b"second")
    assert listing(tmp_path) == ["out.off"] and target.read_bytes() == b"new file\n"
    lepp.io.commit_file(staged)
    assert target.read_bytes() == b"second" and listing(tmp_path) == ["out.off"]
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640  # the replaced file's permission bits are kept
    with pytest.raises(ValueError, match="already committed"):
        lepp.io.commit_file(staged)


def test_discard_and_failures_leave_the_old_file(tmp_path):
    target = tmp_path / "keep.json"
    target.write_bytes(b"old")
    staged = lepp.io.stage_file(target, b"new")
    lepp.io.discard_file(staged)
    lepp.io.discard_file(staged)  # twice is fine
    assert target.read_bytes() == b"old" and listing(tmp_path) == ["keep.json"]

    def chunks():
        yield b"partial"
        raise RuntimeError("generator failed")

    with pytest.raises(RuntimeError, match="generator failed"):
        lepp.io.stage_file(target, chunks())

    def writer(p):
        with open(p, "wb") as f:
            f.write(b"half")
        raise KeyError("writer failed")

    with pytest.raises(KeyError, match="writer failed"):
        lepp.io.stage_file(target, writer)
    assert target.read_bytes() == b"old" and listing(tmp_path) == ["keep.json"]
    with pytest.raises(FileNotFoundError):
        lepp.io.stage_file(tmp_path / "missing" / "x.off", b"x")
    assert listing(tmp_path) == ["keep.json"]


def test_callable_data_gets_a_path_to_the_unnamed_file(tmp_path):
    target = tmp_path / "m.vtu"
    seen = []

    def writer(p):
        seen.append(p)
        with open(p, "wb") as f:
            f.write(b"<VTKFile/>")

    write(target, writer)
    assert seen == [f"/proc/self/fd/{seen[0].rsplit('/', 1)[1]}"]
    assert target.read_bytes() == b"<VTKFile/>" and listing(tmp_path) == ["m.vtu"]


def test_symbolic_links_replace_their_target(tmp_path):
    (tmp_path / "real").mkdir()
    real = tmp_path / "real" / "mesh.off"
    real.write_bytes(b"old")
    link = tmp_path / "link.off"
    link.symlink_to(real)
    write(link, b"through the link")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_bytes() == b"through the link"
    assert listing(tmp_path / "real") == ["mesh.off"] and listing(tmp_path) == ["link.off", "real"]
    dangling = tmp_path / "dangling.off"
    dangling.symlink_to(tmp_path / "real" / "new.off")
    write(dangling, b"created")
    assert dangling.is_symlink() and (tmp_path / "real" / "new.off").read_bytes() == b"created"


def test_targets_that_are_not_regular_files(tmp_path):
    os.mkfifo(tmp_path / "pipe.off")
    with pytest.raises(ValueError, match=r"pipe.off: not a regular file \(lepp replaces its outputs"):
        lepp.io.stage_file(tmp_path / "pipe.off", b"x")
    (tmp_path / "dir.off").mkdir()
    with pytest.raises(IsADirectoryError):
        lepp.io.stage_file(tmp_path / "dir.off", b"x")
    assert listing(tmp_path) == ["dir.off", "pipe.off"]


def test_commit_files_in_order_and_a_failure(tmp_path):
    (tmp_path / "b").mkdir()
    a, b, c = tmp_path / "a.off", tmp_path / "b" / "b.json", tmp_path / "c.png"
    staged = [lepp.io.stage_file(p, p.name.encode()) for p in (a, b, c)]
    os.rmdir(tmp_path / "b")  # b's folder disappears before the commit
    with pytest.raises(FileNotFoundError) as info:
        lepp.io.commit_files(staged)
    assert info.value.filename == str(b)  # the output, not a staging name
    assert a.read_bytes() == b"a.off"  # committed before the failure
    assert listing(tmp_path) == ["a.off"]  # b failed, c was discarded
    assert all(s.fd == -1 and s.name is None for s in staged)
    assert _atomic._no_link_devices == set()  # a missing folder is not a file system without links


def test_os_errors_while_writing_name_the_output(tmp_path, monkeypatch):
    def full(p):
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError) as info:
        lepp.io.stage_file(tmp_path / "big.off", full)
    assert info.value.filename == str(tmp_path / "big.off") and info.value.strerror == "No space left on device"

    def full_at(p):  # a writer (meshio) naming the path it was given
        raise OSError(28, "No space left on device", p)

    with pytest.raises(OSError) as info:
        lepp.io.stage_file(tmp_path / "big.vtu", full_at)
    assert info.value.filename == str(tmp_path / "big.vtu")
    os.chmod(tmp_path, 0o500)
    try:
        if os.geteuid() != 0:  # root writes anywhere
            with pytest.raises(PermissionError) as info:
                lepp.io.stage_file(tmp_path / "big.off", b"x")
            assert info.value.filename == str(tmp_path / "big.off")
    finally:
        os.chmod(tmp_path, 0o700)
    assert listing(tmp_path) == []


def test_named_staging_where_o_tmpfile_is_missing(tmp_path, monkeypatch):
    monkeypatch.setattr(_atomic, "_O_TMPFILE", 0)
    target = tmp_path / "t.off"
    target.write_bytes(b"old")
    staged = lepp.io.stage_file(target, b"new")
    hidden = os.path.basename(staged.name)
    assert hidden.startswith(".t.off.") and hidden.endswith(".tmp") and listing(tmp_path) == [hidden, "t.off"]
    lepp.io.commit_file(staged)
    assert target.read_bytes() == b"new" and listing(tmp_path) == ["t.off"]


def test_unlinkable_file_system_copies_then_stages_by_name(tmp_path, monkeypatch):
    monkeypatch.setattr(_atomic, "_no_link_devices", set())
    monkeypatch.setattr(_atomic, "_link", lambda fd, dst: False)  # as where linkat gives EXDEV or ENOENT
    for name in ("new.off", "new.off"):  # a new target, then replacing it
        staged = lepp.io.stage_file(tmp_path / name, b"data " * 1000 + name.encode())
        lepp.io.commit_file(staged)
        assert (tmp_path / name).read_bytes() == b"data " * 1000 + name.encode()
        assert listing(tmp_path) == ["new.off"]
    assert _atomic._no_link_devices == {os.stat(tmp_path).st_dev}
    assert lepp.io.stage_file(tmp_path / "x.off", b"x").name is not None  # by name from then on


def test_sweep_removes_only_dead_writers_names(tmp_path):
    import fcntl

    target = tmp_path / "out.off"
    dead = tmp_path / ".out.off.12345.0badf00d.tmp"  # a writer killed while it held this name
    alive = tmp_path / ".out.off.23456.cafe0123.tmp"
    other = tmp_path / ".other.off.12345.0badf00d.tmp"  # another target's
    unrelated = tmp_path / ".out.off.backup.tmp"
    for p in (dead, alive, other, unrelated):
        p.write_bytes(b"x")
    with open(alive, "rb") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # its writer still runs
        write(target, b"new")
        assert listing(tmp_path) == sorted(p.name for p in (alive, other, unrelated, target))


def test_signals_are_held_during_commits(tmp_path):
    got = []
    old = signal.signal(signal.SIGTERM, lambda s, f: got.append(s))
    try:
        with _atomic._signals_held():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
            assert got == []
        assert got == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, old)


def test_commits_from_another_thread(tmp_path):
    import threading

    failures = []

    def work():
        try:
            write(tmp_path / "t.off", b"from a thread")  # signals cannot be held there: committed all the same
        except BaseException as e:
            failures.append(e)

    handlers = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)]
    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert failures == [] and (tmp_path / "t.off").read_bytes() == b"from a thread"
    assert [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)] == handlers


# -- killed writers ----------------------------------------------------------------------------

SIZE = 1 << 24  # 16 MB a version, written in 1 MB chunks
CHILD = r"""
import importlib.util, sys
spec = importlib.util.spec_from_file_location("lepp_atomic", sys.argv[1])
atomic = importlib.util.module_from_spec(spec)
spec.loader.exec_module(atomic)
if sys.argv[3] == "named":
    atomic._O_TMPFILE = 0
versions = [b"A" * (1 << 20), b"B" * (1 << 20)]
print("ready", flush=True)
i = 0
while True:  # stage and commit the two versions in turn until killed
    atomic.commit_files([atomic.stage_file(sys.argv[2], (versions[i % 2] for _ in range(16)))])
    i += 1
"""


def kill_loop(tmp_path, mode, kills=20):
    target = tmp_path / "out.bin"
    target.write_bytes(b"A" * SIZE)
    complete = (b"A" * SIZE, b"B" * SIZE)
    rng = random.Random(12)
    for i in range(2 * kills):
        sig = (signal.SIGKILL, signal.SIGTERM)[i % 2]
        child = subprocess.Popen([sys.executable, "-c", CHILD, _atomic.__file__, str(target), mode],
                                 stdout=subprocess.PIPE)
        assert child.stdout.readline() == b"ready\n"
        time.sleep(rng.uniform(0.0, 0.06))
        child.send_signal(sig)
        assert child.wait(timeout=30) == -sig
        child.stdout.close()
        assert target.read_bytes() in complete, (mode, i)
        yield i, sig, child.pid, listing(tmp_path)


def test_killed_writer_leaves_old_or_new_and_nothing_else(tmp_path):
    """SIGKILL and SIGTERM, 20 of each, at random moments of a loop of 16 MB writes.

    SIGTERM never leaves anything (the data is unnamed, the commit holds the
    signal back). SIGKILL can land in the one instant between the two system
    calls that replace an existing target (link to a hidden name, rename it):
    then that writer's hidden name is left, and the next write sweeps it.
    Staging by name would leave a file after about a third of these kills.
    """
    for i, sig, pid, names in kill_loop(tmp_path, "unnamed"):
        if sig == signal.SIGTERM:
            assert names == ["out.bin"], i
        else:
            assert names[-1] == "out.bin" and all(n.startswith(f".out.bin.{pid}.") for n in names[:-1]), (i, names)
            assert len(names) <= 2, (i, names)
            if len(names) == 2:
                write(tmp_path / "out.bin", b"A" * SIZE)
                assert listing(tmp_path) == ["out.bin"], i


def test_killed_named_writer_is_swept_by_the_next(tmp_path):
    """Without O_TMPFILE a killed writer can leave its hidden name; the next write of the target removes it."""
    for i, _, _, names in kill_loop(tmp_path, "named", kills=5):
        assert names[-1] == "out.bin" and len(names) <= 2, (i, names)  # at most the killed writer's own
        assert all(n.startswith(".out.bin.") and n.endswith(".tmp") for n in names[:-1])
    write(tmp_path / "out.bin", b"final")
    assert listing(tmp_path) == ["out.bin"]
