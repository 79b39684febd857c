"""Atomic output files that leave nothing behind when the writing process dies.

`stage_file(path, data)` writes a new file that no directory lists yet;
`commit_file` (one file) or `commit_files` (the outputs of one command, in
order) puts it in place of `path` at once; `discard_file` drops it. A process
killed at any instant (SIGKILL, SIGTERM, a crash) leaves `path` either as it
was or complete with the new data, and no temporary file; the one exception is
a SIGKILL in the instant between the two system calls that replace an existing
target (point 2 below), which leaves one hidden name that the next write of
that target removes.

How (Linux, the usual case):

1. **Staging** opens an *unnamed* file in the target's folder
   (`open(folder, O_TMPFILE)`): an inode no directory entry points to. The
   data goes there; if the process dies, the kernel frees the inode when the
   descriptor closes, so nothing is ever left on disk.
2. **Committing** gives the inode its name. `linkat` is the only call that
   names an unnamed file, and it cannot replace an existing name (`EEXIST`),
   so:
   - a new target is linked straight to its name (`linkat(fd, "",
     AT_FDCWD, target, AT_EMPTY_PATH)`, or `linkat` of the magic link
     `/proc/self/fd/N` with `AT_SYMLINK_FOLLOW`: whichever the kernel
     allows; the first needs `CAP_DAC_READ_SEARCH` before Linux 6.10). One
     system call: no temporary name at all;
   - an existing target is replaced by linking the inode to a hidden name
     beside it (`.NAME.PID.RANDOM.tmp`) and renaming that name over the
     target (`rename` is atomic). The hidden name exists only between those
     two system calls; SIGINT, SIGTERM and SIGHUP are held back meanwhile
     (`commit_files`, main thread), so only SIGKILL or a power cut can
     leave it.
3. **Leftovers are swept.** Every staged inode is locked (`flock`) by its
   writer from the start. Staging a target first removes the hidden names
   beside it that no live process holds a lock on (a writer killed in that
   window, or by older lepp versions, which staged under such names).

Where `O_TMPFILE` is not supported (older kernels, some network and FUSE
file systems, other systems) the data is staged under the hidden name
itself, locked, and renamed at the end; a writer killed while writing then
leaves that name until the next write of the same target sweeps it. Where
the file system refuses to link an unnamed file (`EXDEV`, `ENOENT`), its
data is copied to a hidden name in the kernel (`copy_file_range`) and that
folder's device is staged by name from then on.

Writing through a symbolic link replaces the link's target, as `cp` does; an
existing target keeps its permission bits. A target that exists and is not a
regular file (a folder, a device such as `/dev/null`, a FIFO) is refused.
Data is not `fsync`ed: the promise covers the writing process's death, not
the machine's.

Standard library only (no lepp imports), so a test can load this file alone
in a child process.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import re
import signal
import stat
from typing import Callable, Iterable

try:
    import fcntl
except ImportError:  # pragma: no cover - not Unix: no locks, no sweep
    fcntl = None

__all__ = ["Staged", "stage_file", "commit_file", "commit_files", "discard_file"]

_O_TMPFILE = getattr(os, "O_TMPFILE", 0)  # 0: stage by name
_AT_FDCWD = -100
_AT_EMPTY_PATH = 0x1000
# errors that mean "this file system or kernel cannot do it", not "this write fails"
_UNSUPPORTED = {errno.EOPNOTSUPP, errno.ENOTSUP, errno.EISDIR, errno.EINVAL, errno.ENOSYS, errno.EXDEV,
                errno.ENOENT, errno.EPERM}
_no_link_devices: set[int] = set()  # devices where an unnamed file could not be linked: stage by name
_linkers: list[Callable[[int, str], None]] = []  # the ways of linking that worked, last success first


class Staged:
    """A file written by `stage_file`, not yet in place.

    - `path`: the path as given; `target`: the file that `commit_file`
      replaces (`path` with symbolic links resolved).
    - `fd`: the open descriptor of the data (-1 once committed or discarded).
    - `name`: the hidden staging name, or None for an unnamed (`O_TMPFILE`) file.
    """

    __slots__ = ("path", "target", "fd", "name")

    def __init__(self, path: str, target: str, fd: int, name: str | None):
        self.path, self.target, self.fd, self.name = path, target, fd, name

    def __repr__(self) -> str:
        return f"Staged({self.path!r}, {'unnamed' if self.name is None else 'named'})"


def _hidden_name(target: str) -> str:
    folder, base = os.path.split(target)
    return os.path.join(folder, f".{base}.{os.getpid()}.{os.urandom(4).hex()}.tmp")


def _lock(fd: int) -> None:
    if fcntl is not None:
        fcntl.flock(fd, fcntl.LOCK_EX)


def _sweep(target: str) -> None:
    """Remove the hidden staging names of `target` that no live writer holds locked."""
    if fcntl is None:
        return
    folder, base = os.path.split(target)
    pattern = re.compile(rf"\.{re.escape(base)}\.\d+\.[0-9a-f]{{8}}\.tmp")
    try:
        entries = [e.name for e in os.scandir(folder) if pattern.fullmatch(e.name)]
    except OSError:
        return
    for name in entries:
        path = os.path.join(folder, name)
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            continue
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                continue
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # fails while its writer lives
            os.unlink(path)
        except OSError:
            pass
        finally:
            os.close(fd)


def _open_named(target: str) -> tuple[int, str]:
    """A new, locked file under a hidden name beside `target`."""
    while True:
        name = _hidden_name(target)
        fd = os.open(name, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
        _lock(fd)
        try:  # a sweep may have taken the name between open and lock: then try another
            if os.stat(name).st_ino == os.fstat(fd).st_ino:
                return fd, name
        except FileNotFoundError:
            pass
        os.close(fd)


def _open_unnamed(folder: str) -> int | None:
    """A new unnamed file in `folder` (`O_TMPFILE`), locked; None where that is unsupported."""
    if not _O_TMPFILE or not os.path.isdir("/proc/self/fd"):
        return None
    try:
        st = os.stat(folder)
        if st.st_dev in _no_link_devices:
            return None
        fd = os.open(folder, _O_TMPFILE | os.O_RDWR, 0o666)
    except OSError as e:
        if e.errno in _UNSUPPORTED - {errno.ENOENT, errno.EPERM}:
            return None
        raise
    _lock(fd)
    return fd


def _write(fd: int, data, write_path: str) -> None:
    if callable(data):
        data(write_path)
        return
    with open(fd, "wb", closefd=False) as f:
        for chunk in [data] if isinstance(data, (bytes, bytearray, memoryview)) else data:
            f.write(chunk)


def stage_file(path, data) -> Staged:
    """Write `data` to a new file that replaces `path` once committed (`commit_file`).

    `data`: `bytes`, an iterable of `bytes`, or a callable `write(p)` that
    writes the whole file at the path `p` it is given (for writers that want
    a path, such as meshio's: `p` is `/proc/self/fd/N` or the hidden staging
    name, so a writer must not take the format from `p`'s extension).

    **Returns:** a `Staged`. `path` is resolved through symbolic links; an
    existing target must be a regular file (else `IsADirectoryError`, or
    `ValueError` for devices, FIFOs...) and its permission bits are kept. On
    any error nothing is left and the exception propagates (an `OSError`
    from writing names `path`). See the module docstring for how.
    """
    path = os.fspath(path)
    target = os.path.realpath(path)
    mode = None
    try:
        st = os.stat(target)
    except FileNotFoundError:
        pass
    else:
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(errno.EISDIR, "Is a directory", path)
        if not stat.S_ISREG(st.st_mode):
            raise ValueError(f"{path}: not a regular file (lepp replaces its outputs, it does not write into "
                             "devices or pipes)")
        mode = stat.S_IMODE(st.st_mode)
    _sweep(target)
    try:
        fd = _open_unnamed(os.path.dirname(target))
        name = None
        if fd is None:
            fd, name = _open_named(target)
    except OSError as e:
        raise _naming(e, path) from None
    staged = Staged(path, target, fd, name)
    write_path = f"/proc/self/fd/{fd}" if name is None else name
    try:
        _write(fd, data, write_path)
        if mode is not None:  # after writing: a read-only mode would stop a writer that reopens the file
            os.fchmod(fd, mode)
    except BaseException as e:
        discard_file(staged)
        if isinstance(e, OSError) and e.filename in (None, write_path):
            raise _naming(e, path) from None
        raise
    return staged


def _naming(e: OSError, path: str) -> OSError:
    """`e` as the same kind of `OSError` naming `path` (the output, not a staging name or folder)."""
    return OSError(e.errno, e.strerror, path) if e.strerror else e


def _link_empty_path(fd: int, dst: str) -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.linkat(fd, b"", _AT_FDCWD, os.fsencode(dst), _AT_EMPTY_PATH) != 0:
        e = ctypes.get_errno()
        raise OSError(e, os.strerror(e), dst)


def _link_proc(fd: int, dst: str) -> None:
    os.link(f"/proc/self/fd/{fd}", dst, follow_symlinks=True)


def _link(fd: int, dst: str) -> bool:
    """Give the unnamed file `fd` the new name `dst`; False if the kernel allows no way to."""
    folder = os.path.dirname(dst)
    if not os.path.isdir(folder):  # not a failure of linking (ENOENT would read as one)
        raise FileNotFoundError(errno.ENOENT, "No such file or directory", folder)
    for way in _linkers + [w for w in (_link_empty_path, _link_proc) if w not in _linkers]:
        try:
            way(fd, dst)
        except (OSError, AttributeError) as e:  # AttributeError: a libc without linkat
            if isinstance(e, OSError) and e.errno not in _UNSUPPORTED:
                raise
            continue
        if way in _linkers:
            _linkers.remove(way)
        _linkers.insert(0, way)  # tried first next time
        return True
    return False


def _copy_to_name(staged: Staged) -> str:
    """The unnamed file's data in a new hidden name beside the target (when it cannot be linked)."""
    fd, name = _open_named(staged.target)
    try:
        os.fchmod(fd, stat.S_IMODE(os.fstat(staged.fd).st_mode))
        size = os.fstat(staged.fd).st_size
        done = 0
        while done < size:
            try:  # in the kernel (a reflink where the file system has them)
                n = os.copy_file_range(staged.fd, fd, size - done, done, done)
            except (OSError, AttributeError):  # not on this file system or Python: through memory
                n = os.pwrite(fd, os.pread(staged.fd, min(size - done, 1 << 24), done), done)
            if n == 0:
                raise OSError(errno.EIO, "short copy", staged.path)
            done += n
    except BaseException:
        os.close(fd)
        os.unlink(name)
        raise
    os.close(staged.fd)
    staged.fd, staged.name = fd, name
    return name


def commit_file(staged: Staged) -> None:
    """Put a staged file in place of its target, atomically (see the module docstring).

    On error the staged file is discarded, the target is left as it was and
    the exception propagates.
    """
    if staged.fd < 0:
        raise ValueError(f"{staged.path}: already committed or discarded")
    try:
        if staged.name is None:
            if not os.path.lexists(staged.target):
                try:
                    if _link(staged.fd, staged.target):
                        os.close(staged.fd)
                        staged.fd = -1
                        return
                    _no_link_devices.add(os.fstat(staged.fd).st_dev)
                    _copy_to_name(staged)
                except FileExistsError:  # created meanwhile: replace it below
                    pass
            if staged.name is None:
                name = _hidden_name(staged.target)
                if _link(staged.fd, name):
                    staged.name = name
                else:
                    _no_link_devices.add(os.fstat(staged.fd).st_dev)
                    _copy_to_name(staged)
        os.replace(staged.name, staged.target)
        staged.name = None
        os.close(staged.fd)
        staged.fd = -1
    except BaseException as e:
        discard_file(staged)
        if isinstance(e, OSError):
            raise _naming(e, staged.path) from None
        raise


def discard_file(staged: Staged) -> None:
    """Drop a staged file (nothing is left of it). Safe to call twice, or after `commit_file`."""
    if staged.name is not None:
        with contextlib.suppress(OSError):
            os.unlink(staged.name)
        staged.name = None
    if staged.fd >= 0:
        with contextlib.suppress(OSError):
            os.close(staged.fd)
        staged.fd = -1


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT, SIGTERM and SIGHUP back while the block runs (main thread only), then deliver them."""
    got: list[int] = []
    saved = {}
    for sig in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is None:
            continue
        old = signal.getsignal(sig)
        if old is None or old == signal.SIG_IGN:  # installed outside Python, or ignored: leave it
            continue
        try:
            signal.signal(sig, lambda s, frame: got.append(s))
        except ValueError:  # not the main thread: Python runs handlers there only
            break
        saved[sig] = old
    try:
        yield
    finally:
        for sig, old in saved.items():
            signal.signal(sig, old)
        for sig in got:
            os.kill(os.getpid(), sig)


def commit_files(staged: Iterable[Staged]) -> None:
    """Commit several staged files in order (the outputs of one command), signals held meanwhile.

    If one fails, it and every later one are discarded (the earlier ones
    are in place) and the exception propagates.
    """
    staged = list(staged)
    with _signals_held():
        for i, s in enumerate(staged):
            try:
                commit_file(s)
            except BaseException:
                for rest in staged[i + 1 :]:
                    discard_file(rest)
                raise


def _atomic_write(path, data) -> None:
    """`stage_file(path, data)` committed at once."""
    commit_files([stage_file(path, data)])
