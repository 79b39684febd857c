"""Reading Triangle's `.node`/`.ele` files (or formatting OFF vertex lines) in a child process while this one works.

`lepp mesh` on large Triangle files spends longer parsing them (NumPy, one
core) than anything else it does in a fresh process, including loading the
JAX kernels and running them once on the padded shapes (`work`).
The machine has two cores, so the work can overlap: a forked child parses
the `.node` file (the largest part: a float parse of every coordinate) and
writes the points into shared memory while the parent runs `work(T, V)` (the
CLI warms `lepp.mesh` up for the padded shapes), parses the `.ele` file and
finds the triangles' neighbours from its vertex numbers alone
(`neighbors_by_sorting`, the costly part of checking the triangles); the
parent then builds and checks the triangulation (`from_arrays` given those
neighbours, which it checks beside its corner scan). Threads do not help for the parsing: NumPy's text parser
holds the GIL (beside a busy thread, `np.fromstring` of a 1e6-point `.node`
took hundreds of times longer: docs/performance.md).

The child is used only on Linux, for inputs of at least `min_triangles`
triangles (env `LEPP_BACKGROUND_READ_MIN`, default 100000), and only in the
`lepp` program's own process (`lepp.cli.main()` called without arguments),
which reads its input before it runs any JAX computation: forking a running
XLA runtime is unsafe, and an in-process `main(argv)` may run inside a
program that has one. Otherwise, or if the child fails for any reason other than invalid
input, the files are read here, after `work`. Invalid input raises the same
`ValueError` as `Triangulation.from_triangle_files`.
"""

from __future__ import annotations

import mmap
import os
import signal
import sys
from typing import Callable

import numpy as np

from .._accel import HUGE_PAGES_MIN_POINTS
from ..triangulation import COMMENT, NodeIds, ele_indices, ele_table, read_node  # (no JAX: `start_early`)

__all__ = ["read_triangle_files", "start_early", "EarlyReader", "EarlyPoints", "early_points", "vertex_text_beside",
           "VertexText"]

_DEFAULT_MIN_TRIANGLES = 100_000


def _header(path: str, count: int) -> list[int] | None:
    """The first `count` integers of a Triangle file (its header line), or None if unclear."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
    except OSError:
        return None
    head = COMMENT.sub(b"", head[: head.rfind(b"\n") + 1] if b"\n" in head else head)
    tokens = head.split()[:count]
    try:
        return [int(t) for t in tokens] if len(tokens) == count else None
    except ValueError:
        return None


def _can_fork(fork: bool) -> bool:
    return fork and sys.platform.startswith("linux") and hasattr(os, "fork")


def _child_pays_off(triangles: int, fork: bool) -> bool:
    """Whether a child may be forked (`_can_fork`) and the input has at least `min_triangles` triangles."""
    return triangles >= max(_min_triangles(), 1) and _can_fork(fork)


def _min_triangles() -> int:
    try:
        return int(float(os.environ.get("LEPP_BACKGROUND_READ_MIN", _DEFAULT_MIN_TRIANGLES)))
    except ValueError:
        return _DEFAULT_MIN_TRIANGLES


class _Child:
    """A forked reader: length-prefixed messages on a pipe, arrays in shared memory."""

    def __init__(self, pid: int, fd: int):
        self.pid, self.fd = pid, fd

    def message(self) -> bytes | None:
        """The next message, or None if the child ended without sending it."""
        head = self._read(8)
        if head is None:
            return None
        return self._read(int.from_bytes(head, "little"))

    def _read(self, n: int) -> bytes | None:
        parts, got = [], 0
        while got < n:
            chunk = os.read(self.fd, n - got)
            if not chunk:
                return None
            parts.append(chunk)
            got += len(chunk)
        return b"".join(parts)

    def close(self, kill: bool = True) -> None:
        """Reap the child (killing it first unless it is known to be done)."""
        if self.fd < 0:
            return
        os.close(self.fd)
        self.fd = -1
        try:
            if kill:
                os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
        except OSError:
            pass


def _fork(run: Callable[[int], None]) -> _Child:
    """A forked child that runs `run(w)` (`w`: its end of the message pipe) and leaves without any teardown."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            os.close(r)
            run(w)
        finally:
            os._exit(0)
    os.close(w)
    return _Child(pid, r)


def _send(fd: int, payload: bytes) -> None:
    data = len(payload).to_bytes(8, "little") + payload
    while data:
        data = data[os.write(fd, data) :]


class VertexText:
    """The OFF vertex lines of the points, formatted by the reading child after it handed them over.

    `result()` waits for them and returns the text as an iterator of
    `bytes`-like pieces (memoryviews of the shared buffer), or None if the
    child could not produce them (then format them here); `close()` stops
    the child if the text is not wanted. Host only.

    The text is read once, on its way to the output file: each piece is
    valid until the next one is taken, and its memory is then given back
    (`_given_back`), so that this process never holds the pages of the
    whole text beside the mesh (its peak memory: docs/performance.md).
    """

    def __init__(self, child: _Child | None, shared: mmap.mmap | None):
        self._child, self._shared = child, shared

    def result(self):
        if self._child is None:
            return None
        msg = self._child.message()
        self._child.close(kill=msg is None)
        self._child = None
        if msg is None or not msg.startswith(b"text:"):
            return None
        return _given_back(self._shared, int(msg[len(b"text:") :]))

    def close(self) -> None:
        if self._child is not None:
            self._child.close()
            self._child = None


#: Bytes of vertex text written before their pages are given back (a multiple of the page size).
_PIECE = 1 << 24


def _given_back(shared: mmap.mmap, n: int):
    """The first `n` bytes of `shared` in pieces of `_PIECE`; the pages of each are freed (`MADV_REMOVE`, where
    the system has it) once the next piece is taken: the caller has written it out by then."""
    view = memoryview(shared)
    try:
        for start in range(0, n, _PIECE):
            piece = view[start : min(start + _PIECE, n)]
            yield piece
            piece.release()
            try:
                shared.madvise(mmap.MADV_REMOVE, start, min(_PIECE, n - start))
            except (AttributeError, OSError, ValueError):  # no such advice here: the pages stay until the end
                pass
    finally:
        view.release()


_LINE_BYTES = 52  # longest OFF vertex line: two 24-character floats, " ", " 0\n"


class _Early:
    """A child forked by `start_early` before this process imported JAX, reading the files `paths`."""

    def __init__(self, paths: tuple[str, ...], child: "_Child"):
        self.paths, self.child = paths, child

    def reads(self, *paths: str) -> bool:
        """Whether it reads these files."""
        return self.child is not None and tuple(map(os.path.realpath, paths)) == tuple(map(os.path.realpath, self.paths))

    def close(self) -> None:
        """Stop and reap the child, and let its buffers go."""
        if self.child is not None:
            self.child.close()
        self.child = None
        self._let_go()

    def _let_go(self) -> None:
        pass


class EarlyReader(_Early):
    """The early child of Triangle files: it parses the `.ele` file (the parent needs it first, for the
    neighbours), then the `.node` file, then formats the OFF vertex lines. `read_triangle_files` takes it
    over when it reads the input the command line turned out to name; `close()` stops it otherwise. Host only."""

    def __init__(self, node: str, ele: str, V: int, T: int, cols: int, child: "_Child", shared: mmap.mmap,
                 table: mmap.mmap, text: mmap.mmap):
        super().__init__((node, ele), child)
        self.V, self.T, self.cols = V, T, cols
        self.shared, self.table, self.text = shared, table, text

    def _let_go(self) -> None:
        self.shared = self.table = self.text = None

    def take_over(self):
        """`(child, shared, text, (table, T, cols))` for `read_triangle_files`, which owns them from now on."""
        taken = self.child, self.shared, self.text, (self.table, self.T, self.cols)
        self.child = None
        self._let_go()
        return taken


class EarlyPoints(_Early):
    """The early child of a file of points (text, `lepp.io.read_text_points`, or a `.node` without `.ele`):
    it parses it into shared memory (`early_points` takes the points). Host only."""

    def __init__(self, path: str, child: "_Child", shared: mmap.mmap):
        super().__init__((path,), child)
        self.shared = shared

    def _let_go(self) -> None:
        self.shared = None


def early_points(early: _Early | None, path: str) -> np.ndarray | None:
    """The `(V, 2)` float64 points that the early reader `early` parsed from `path`, or None: no such reader,
    it reads another file, or it failed for any reason (then read the file here: its errors are this
    process's own). Stops the child either way."""
    if not isinstance(early, EarlyPoints):
        return None
    if not early.reads(path):
        early.close()
        return None
    msg = early.child.message()
    shared = early.shared
    early.close()
    if msg is None or not msg.startswith(b"points "):
        return None
    V = int(msg[len(b"points ") :])
    return np.frombuffer(shared, np.float64, 2 * V).reshape(V, 2)


def start_early(argv: list[str]) -> _Early | None:
    """Fork the reader of `lepp mesh`'s input at once, before this process imports JAX (the `lepp`
    program's first step: importing the meshing code takes longer than anything but the parse).

    `argv` is the command line (`sys.argv[1:]`); it is not parsed here, only
    looked at: a `mesh` command with one argument ending in `.node` (any
    case), with its `.ele` beside it and headers announcing at least
    `min_triangles` triangles and fewer than `HUGE_PAGES_MIN_POINTS` points
    (larger inputs start the program again first: `lepp._accel`), gives an
    `EarlyReader`; such a `.node` without `.ele` (points, at least
    `min_triangles / 2`), or else one argument that names a text file of
    points (`lepp.io.TEXT_POINT_FORMATS`) of at least `10 min_triangles`
    bytes (about 20 bytes a point, two triangles a point), an `EarlyPoints`.
    A guess that the parsed command line does not confirm costs only the
    child's work (the reader of the input stops it). None where no child is
    started.
    """
    if not argv or argv[0] != "mesh" or not _can_fork(True):
        return None
    nodes = [a for a in argv[1:] if a.lower().endswith(".node")]
    if len(nodes) == 1:
        node = nodes[0]
        if os.path.exists(node[: -len(".node")] + ".ele"):
            return _early_triangle_files(node)
        head = _header(node, 1)  # points alone (below the restart's size, as for the files above)
        if head is None or not 0 < head[0] < HUGE_PAGES_MIN_POINTS or not _child_pays_off(2 * head[0], True):
            return None
        return _early_points(node, lambda: read_node(node)[0])
    from ..io import TEXT_POINT_FORMATS, read_text_points

    texts = [a for a in argv[1:] if os.path.splitext(a.lower())[1] in TEXT_POINT_FORMATS]
    if len(texts) != 1 or nodes:
        return None
    path = texts[0]
    try:
        size = os.path.getsize(path)
    except OSError:
        return None
    if not _child_pays_off(size // 10, True):
        return None
    options = TEXT_POINT_FORMATS[os.path.splitext(path.lower())[1]]
    return _early_points(path, lambda: read_text_points(path, **options))


def _early_triangle_files(node: str) -> EarlyReader | None:
    ele = node[: -len(".node")] + ".ele"
    hn, he = _header(node, 4), _header(ele, 3)
    if hn is None or he is None or he[1] not in (3, 6) or he[2] < 0 or not 0 < hn[0] < HUGE_PAGES_MIN_POINTS \
            or not _child_pays_off(he[0], True):
        return None
    V, T, cols = hn[0], he[0], 1 + he[1] + he[2]
    try:
        shared = mmap.mmap(-1, 24 * V)  # anonymous, shared with the child (`read_triangle_files`)
        table = mmap.mmap(-1, 8 * T * cols)  # the .ele table, int64 or float64
        text = mmap.mmap(-1, _LINE_BYTES * V)
    except (OSError, OverflowError, ValueError):
        return None
    child = _fork(lambda w: _child_main(w, node, shared, V, text, ele=(ele, table, T, cols)))
    return EarlyReader(node, ele, V, T, cols, child, shared, table, text)


def _early_points(path: str, parse: Callable[[], np.ndarray]) -> EarlyPoints | None:
    try:
        capacity = os.path.getsize(path) // 3 + 1  # a point's line has at least 3 bytes ("0 0")
        shared = mmap.mmap(-1, 16 * capacity)  # anonymous, shared with the child; only the points' pages are used
    except (OSError, OverflowError, ValueError):
        return None
    return EarlyPoints(path, _fork(lambda w: _points_child(w, parse, shared, capacity)), shared)


def _points_child(w: int, parse: Callable[[], np.ndarray], shared: mmap.mmap, capacity: int) -> None:
    """What the early child of a points file does: one message, `points V` (`parse()`'s points in `shared`)
    or `fallback` (any error: the parent reads the file itself and reports it)."""
    try:
        points = parse()
        if points.dtype != np.float64 or points.shape[0] > capacity:
            raise ValueError
        np.frombuffer(shared, np.float64, points.size)[...] = points.reshape(-1)
    except BaseException:
        _send(w, b"fallback")
        return
    _send(w, b"points %d" % points.shape[0])


def read_triangle_files(node: str, ele: str, work: Callable[[int, int], None] | None = None,
                        vertex_text: bool = False, *, fork: bool = False, early: _Early | None = None):
    """`Triangulation.from_triangle_files(node, ele=ele)`, its `.node` parsed by a child beside `work(T, V)`.

    **Arguments:** paths of the `.node` and `.ele` files; `work`: optional
    callable given the number of triangles and of points announced by the
    headers, run in this process while a forked child parses the `.node`
    file (its exceptions are ignored: it is meant for warm-ups); this process
    then parses the `.ele` file and, once the child has handed the points
    over, builds and checks the triangulation. `vertex_text`: the child then
    also formats the OFF vertex lines of the points
    (`lepp.io._text.off_vertex_chunks`) while this process goes on; `fork`:
    whether this process may fork at all (only the `lepp` program itself,
    which has started no JAX backend before it reads its input). `early`:
    the `EarlyReader` of `start_early`, if any: used (the `.ele` file is then
    parsed by it too) when it reads these files, else stopped. The child is
    not used, and the files are read here, when it cannot be (module docs).

    **Returns:** `(triangulation, text)`: the validated `Triangulation`
    (points float64 as parsed) and a `VertexText` (its `result()` is None
    when no child formatted the text). Errors are those of
    `from_triangle_files`, the `.node` file's first.
    """
    from ..triangulation import Triangulation, neighbors_by_sorting

    if early is not None and not early.reads(node, ele):
        early.close()
        early = None
    if early is not None:  # ours now: its buffers go when this is done with them
        V, T = early.V, early.T
        child, shared, text, ele_buffer = early.take_over()
    else:
        ele_buffer = None
        hn, he = _header(node, 4), _header(ele, 3)
        if work is None or hn is None or he is None or not _child_pays_off(he[0], fork):
            return Triangulation.from_triangle_files(node, ele=ele), VertexText(None, None)
        V, T = hn[0], he[0]
        try:
            shared = mmap.mmap(-1, 24 * V)  # anonymous, shared with the child: points (V, 2) float64, ids (V,) int64
            text = mmap.mmap(-1, max(_LINE_BYTES * V, 1)) if vertex_text else None
        except (OSError, OverflowError, ValueError):  # absurd header: let the plain reader explain
            return Triangulation.from_triangle_files(node, ele=ele), VertexText(None, None)
        child = _fork(lambda w: _child_main(w, node, shared, V, text))  # parse the .node, hand the points over
    try:
        if work is not None:
            try:
                work(T, V)
            except Exception:
                pass
        table, ele_error = _ele_of(child, ele_buffer, ele)
        # and the neighbours, which need no coordinates: `from_arrays` then checks them beside its corner scan
        neighbors = None if table is None else neighbors_by_sorting(table[0][:, 1:4])
        status = child.message() if table is not None or ele_error is not None else None
    except BaseException:  # interrupted: do not leave the child behind
        child.close()
        raise
    if status is None or not status.startswith(b"ok "):
        child.close()
        if status is not None and status.startswith(b"error:"):  # the .node file's error comes first
            raise ValueError(status[len(b"error:") :].decode("utf-8", "replace"))
        return Triangulation.from_triangle_files(node, ele=ele), VertexText(None, None)
    try:
        if ele_error is not None:
            raise ele_error
        first, contiguous = (int(x) for x in status[3:].split())
        ids = np.frombuffer(shared, np.int64, V, 16 * V)
        points = np.frombuffer(shared, np.float64, 2 * V, 0).reshape(V, 2)
        tri = Triangulation.from_arrays(points, ele_indices(table, ele, NodeIds(first, ids, bool(contiguous), first)),
                                        neighbors)
    except BaseException:
        child.close()
        raise
    if text is None or not vertex_text:
        child.close(kill=early is not None)  # an early child formats the text next: not wanted
        return tri, VertexText(None, None)
    return tri, VertexText(child, text)


def _ele_of(child: "_Child", early: tuple[mmap.mmap, int, int] | None, ele: str):
    """`(table, error)`: the `.ele` file's `ele_table` (or the `ValueError` it raised), parsed here, or by the
    early child (its first message) into `early` `(buffer, T, cols)`; `(None, None)` if that child failed
    otherwise (then read it all here)."""
    if early is None:
        try:
            return ele_table(ele), None
        except ValueError as e:
            return None, e
    msg = child.message()
    if msg is not None and msg.startswith(b"ele "):
        dtype = np.dtype(msg[len(b"ele ") :].decode())
        buffer, T, cols = early
        return (np.frombuffer(buffer, dtype, T * cols).reshape(T, cols), cols), None
    if msg is not None and msg.startswith(b"ele-error:"):
        return None, ValueError(msg[len(b"ele-error:") :].decode("utf-8", "replace"))
    return None, None


def _child_main(w: int, node: str, shared: mmap.mmap, V: int, text: mmap.mmap | None, ele=None) -> None:
    """What the forked child does: parse the `.node` file; every outcome is one message (or two with the text).

    With `ele` `(path, buffer, T, cols)` (`start_early`) it parses that `.ele` file first, into the buffer:
    one message more before, `ele DTYPE` or `ele-error:MESSAGE` (or `fallback`, and nothing after).
    """
    if ele is not None:
        path, buffer, T, cols = ele
        try:
            table = ele_table(path)[0]
        except ValueError as e:
            table = None
            _send(w, b"ele-error:" + str(e).encode("utf-8", "replace"))
        except BaseException:
            _send(w, b"fallback")
            return
        if table is not None:
            if table.shape != (T, cols) or table.dtype.itemsize != 8:  # (not what the headers announced)
                _send(w, b"fallback")
                return
            np.frombuffer(buffer, table.dtype, T * cols).reshape(T, cols)[...] = table
            _send(w, b"ele " + table.dtype.str.encode())
    try:
        points, ids = read_node(node)
        if points.shape != (V, 2) or points.dtype != np.float64:
            _send(w, b"fallback")
            return
        np.frombuffer(shared, np.float64, 2 * V, 0).reshape(V, 2)[...] = points  # straight into the shared buffer
        np.frombuffer(shared, np.int64, V, 16 * V)[...] = ids.ids
    except ValueError as e:
        _send(w, b"error:" + str(e).encode("utf-8", "replace"))
        return
    except BaseException:
        _send(w, b"fallback")
        return
    _send(w, b"ok %d %d" % (ids.first, ids.contiguous))
    if text is not None:
        _format_vertex_lines(w, points, text)


def _format_vertex_lines(w: int, points: np.ndarray, text: mmap.mmap) -> None:
    """In a child: the OFF vertex lines of `points` into `text`, then the message `text:LENGTH` (or `fallback`)."""
    from ..io import off_vertex_chunks

    n = 0
    try:
        for chunk in off_vertex_chunks(points):
            text[n : n + len(chunk)] = chunk
            n += len(chunk)
    except BaseException:
        _send(w, b"fallback")
        return
    _send(w, b"text:%d" % n)


def vertex_text_beside(points: np.ndarray, *, fork: bool = False) -> VertexText:
    """The OFF vertex lines of `points` `(V, 2)` float64, formatted by a forked child while this process goes on.

    For `lepp mesh --random`: the child formats while this process
    triangulates (Triangle holds the GIL, so a thread could not). The same
    conditions as `read_triangle_files` (Linux, the `lepp` program's own
    process, before any JAX computation, from `min_triangles` triangles,
    counted as `2 V`); otherwise, or if the child fails, `result()` is None
    and the caller formats the lines itself.
    """
    if not _child_pays_off(2 * points.shape[0], fork):
        return VertexText(None, None)
    try:
        text = mmap.mmap(-1, max(_LINE_BYTES * points.shape[0], 1))  # anonymous, shared with the child
    except (OSError, OverflowError, ValueError):
        return VertexText(None, None)
    return VertexText(_fork(lambda w: _format_vertex_lines(w, points, text)), text)
