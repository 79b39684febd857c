"""The `lepp` command (also `python -m lepp`).

    lepp mesh INPUT -o OUT.off [--stats STATS.json] [--repair max-area|middle|none]
                               [--triangulator triangle|scipy] [--cells polygon|triangle] [-v] [-q]
    lepp mesh --random N [--seed S] -o OUT.off ...

Adding a subcommand
-------------------
Subcommands live in a registry (`COMMANDS`). To add one, create a module
`src/lepp/cli/_cmd_<name>.py` (it is found and imported by `main`; nothing else to
edit) with a function registered by `@command`:

    import argparse
    from ._main import CLIError, UI, command, add_input_arguments, load_input

    def _arguments(p: argparse.ArgumentParser) -> None:
        add_input_arguments(p)                   # INPUT or --random N --seed S
        p.add_argument("-o", "--output", required=True)

    @command("quality", help="per-polygon quality measures", arguments=_arguments)
    def quality(args: argparse.Namespace, ui: UI) -> int | None:
        with ui.phase("reading"):
            data, source = load_input(args)      # Triangulation or (V, 2) points
        ...                                      # raise CLIError("...") on bad input
        return 0                                 # None also means 0

Rules for subcommand modules: import heavy optional packages (matplotlib)
and JAX (`lepp.studies`, `lepp.polygons.mesh`) inside the functions, not at module
level (`lepp --help` imports every subcommand module, and only the named
subcommand's `arguments` runs: `build_parser`); report bad input by raising
`CLIError`, `ValueError` or `OSError` (`main` prints the one-line
`lepp: error: ...` and exits with status 2, no traceback; so do a
`MemoryError` and scipy's `QhullError`; any other exception is a bug: exit
status 1, one line asking to report it, the traceback only with `-v`);
check every output with `lepp.io.check_outputs` before any work (format,
folder, not an input: `input_files(path)` lists the files an input names)
and write them with `stage_outputs` (unnamed files committed together at the
end, so a failure or a kill leaves no partial or temporary file); time
phases with `ui.phase(name)`, which also shows progress on a terminal (or
always with `--verbose`).

The caches of compiled kernels are enabled by `main` only (never on library
import): lepp's executables and JAX's persistent compilation cache
(`lepp._accel.executable_cache`), in `$LEPP_CACHE_DIR`, else
`$XDG_CACHE_HOME/lepp`, else `~/.cache/lepp`; `LEPP_NO_COMPILE_CACHE=1`
turns them off.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib
import os
import pkgutil
import re
import sys
import threading
import time
import traceback
from typing import Callable, Iterator

from .._accel import HUGE_PAGES_MIN_POINTS, huge_pages, restart_with_malloc_huge_pages  # (no JAX)
from ..polygons import REPAIR_NAMES  # (no JAX: lepp.polygons._criteria)
from ._errors import CLIError
from ._xla_log import live_stderr, xla_log_filtered

__all__ = ["main", "command", "COMMANDS", "CLIError", "UI", "add_input_arguments", "check_input", "load_input",
           "input_files", "stage_outputs"]

EXIT_INPUT = 2  # unreadable or invalid input, bad usage
EXIT_BUG = 1  # an internal error
EXIT_PIPE = 141  # stdout closed by its reader (`lepp quality m.off | head`): 128 + SIGPIPE, as a shell reports it


@dataclasses.dataclass(frozen=True)
class Command:
    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace, "UI"], "int | None"]


COMMANDS: dict[str, Command] = {}


def command(name: str, *, help: str, arguments: Callable[[argparse.ArgumentParser], None] | None = None):
    """Register `run(args, ui) -> int | None` as the subcommand `lepp <name>`."""

    def register(run):
        if name in COMMANDS:
            raise RuntimeError(f"lepp subcommand {name!r} registered twice")
        COMMANDS[name] = Command(name, help, arguments or (lambda p: None), run)
        return run

    return register


# -- progress ---------------------------------------------------------------


class UI:
    """Progress on stderr: phase names with elapsed times.

    With `verbose`, every phase is logged as it starts and ends. Otherwise, on
    a terminal, a phase that is still running after `delay` seconds shows
    `lepp: <phase>...` and then its time; elsewhere nothing is shown.
    """

    def __init__(self, verbose: bool = False, quiet: bool = False, stream=None, delay: float = 1.0):
        self._owned = None
        if stream is None:
            self._owned = stream = live_stderr()  # stays live while `xla_log_filtered` holds fd 2
        self.stream = stream
        self.verbose = verbose and not quiet
        tty = getattr(self.stream, "isatty", lambda: False)()
        self.live = not quiet and not verbose and tty
        self.quiet = quiet
        self.delay = delay
        self.times: dict[str, float] = {}
        self.t_start = time.perf_counter()
        self._lock = threading.Lock()

    def close(self) -> None:
        if self._owned is not None and self._owned is not sys.stderr:
            self._owned.close()
        self._owned = None

    def log(self, message: str) -> None:
        """A line on stderr, only with `--verbose`."""
        if self.verbose:
            self.stream.write(f"lepp: {message}\n")
            self.stream.flush()

    @contextlib.contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Time a phase (recorded in `times[name]`, summed if repeated) and show its progress."""
        shown = [False]

        def show():
            with self._lock:
                if not shown[0] and not done[0]:
                    self.stream.write(f"lepp: {name}...")
                    self.stream.flush()
                    shown[0] = True

        done = [False]
        timer = None
        if self.verbose:
            show()
        elif self.live:
            timer = threading.Timer(self.delay, show)
            timer.daemon = True
            timer.start()
        t0 = time.perf_counter()
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            self.times[name] = self.times.get(name, 0.0) + dt
            if timer is not None:
                timer.cancel()
            with self._lock:
                done[0] = True
                if shown[0]:
                    self.stream.write(f" {dt:.2f} s\n")
                    self.stream.flush()


# -- shared helpers for subcommands ----------------------------------------


def _positive_int(text: str) -> int:
    """A point count for `--random` (`1e6` allowed): at least 3, and arrays that fit in this machine's memory."""
    try:
        n = int(float(text)) if "e" in text.lower() else int(text)
    except (ValueError, OverflowError):
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 3:
        raise argparse.ArgumentTypeError(f"need at least 3 points, got {n}")
    from ..io import too_big

    why = too_big(n, text)
    if why:
        raise argparse.ArgumentTypeError(why)
    return n


def _seed(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {n}")
    return n


INPUT_HELP = ("points: .npy (V, 2) array, .npz (one array, or FILE.npz:NAME), .csv/.txt/.xyz text lines, Triangle "
              ".node; a triangulation: Triangle .node with its .ele beside it, .off of triangles, gmsh .msh (its "
              "physical groups become region borders), .vtu, .vtk, .xdmf, .ply, .obj... (every format meshio reads); "
              "a domain: Triangle .poly")


def add_input_arguments(p: argparse.ArgumentParser) -> None:
    """`INPUT` (any input of `lepp.io.read_input` but a polygon mesh) or `--random N [--seed S]`, and `--triangulator`."""
    p.add_argument("input", nargs="?", metavar="INPUT", help=INPUT_HELP)
    p.add_argument("--random", type=_positive_int, metavar="N",
                   help="instead of INPUT: N uniform random points in the unit square (1e6 allowed)")
    p.add_argument("--seed", type=_seed, default=0, metavar="S", help="seed for --random (default 0)")
    p.add_argument("--triangulator", choices=("triangle", "scipy"), default="triangle",
                   help="Delaunay triangulator for point input (default triangle)")


def check_input(args: argparse.Namespace) -> None:
    """Raise `CLIError` unless exactly one of `INPUT` and `--random` was given."""
    if (args.input is None) == (args.random is None):
        raise CLIError("give either INPUT or --random N (not both)")


def load_input(args: argparse.Namespace, warm_up: Callable[[int, int], None] | None = None,
               vertex_text: bool = False):
    """The input of `add_input_arguments`: `(Triangulation or (V, 2) points, source dict)`.

    Every `INPUT` is read through lepp's reader table (`lepp.io.read_input`,
    points, triangulations and domains; a polygon mesh is an error that says
    so). A domain (`.poly`, triangulated with the domain options of
    `lepp.cli._domain`, or a meshio triangle mesh with integer cell data such
    as gmsh physical groups) gives its constrained triangulation and is kept
    in `args.domain` (written as `attribute` cell data).

    `warm_up(T, V)`, if given, runs while large Triangle `.node`/`.ele` files
    are read by a child process (`lepp.cli._background_read`); it may not run.
    With `vertex_text` that child then formats the OFF vertex lines (for
    `--random` and float64 points read from a file, a child formats them
    while this process meshes), and `args.vertex_text` holds its
    `VertexText` (None for other inputs).
    """
    import numpy as np

    from ._domain import input_domain_options

    args.vertex_text = None
    check_input(args)
    options = input_domain_options(args, args.input)  # CLIError unless INPUT is a .poly, if any is set
    if args.random is not None:
        pts = np.random.default_rng(args.seed).random((args.random, 2))
        if vertex_text:
            from ._background_read import vertex_text_beside

            args.vertex_text = vertex_text_beside(pts, fork=getattr(args, "own_process", False))
        return pts, {"input": None, "random": args.random, "seed": args.seed, "triangulation": args.triangulator}
    path = args.input
    from ..io import read_input
    if path.lower().endswith(".node"):
        ele = path[: -len(".node")] + ".ele"
        if os.path.exists(ele):
            from ._background_read import read_triangle_files

            with open(path, "rb"):  # a missing or unreadable .node: the error `open` gives, as for every input
                pass
            # A .neigh beside them is not read: building the twins by sorting
            # edge keys gives the same arrays and is faster than parsing it.
            try:
                tri, args.vertex_text = read_triangle_files(path, ele, warm_up, vertex_text,
                                                            fork=getattr(args, "own_process", False),
                                                            early=getattr(args, "early_reader", None))
            except ValueError as e:  # Triangulation's checks do not name the files
                if path[: -len(".node")] in str(e):
                    raise
                raise CLIError(f"{path}: {e}") from None
            return tri, {"input": path, "triangulation": os.path.basename(ele)}
    from ._background_read import early_points

    data = early_points(getattr(args, "early_reader", None), path)  # a text file parsed by the early child
    kind = "points"
    if data is None:
        data, kind = read_input(path, ("points", "triangulation", "domain"), **options)
    if kind == "domain":
        args.domain = data
        made = f"Triangle -{data.switches}" if data.switches else os.path.basename(path)
        return data.triangulation, {"input": path, "triangulation": made}
    if kind == "triangulation":
        return data, {"input": path, "triangulation": os.path.basename(path)}
    if vertex_text and data.dtype == np.float64:  # `mesh` keeps the points as they are: the OFF's vertices
        from ._background_read import vertex_text_beside

        args.vertex_text = vertex_text_beside(data, fork=getattr(args, "own_process", False))
    return data, {"input": path, "triangulation": args.triangulator}


def input_files(path: str | None) -> list[str]:
    """The files an input path names, for `lepp.io.check_outputs`: itself, Triangle's `.node`, `.ele` and
    `.neigh` for any of them, and `FILE.npz` for `FILE.npz:NAME` (an array of it)."""
    if path is None:
        return []
    low = path.lower()
    for ext in (".node", ".ele", ".neigh"):
        if low.endswith(ext):
            return [path[: -len(ext)] + e for e in (".node", ".ele", ".neigh")]
    npz = re.fullmatch(r"(.+\.npz):[^/\\:]+", path, re.IGNORECASE)
    return [path, npz.group(1)] if npz else [path]


@contextlib.contextmanager
def stage_outputs() -> Iterator[Callable]:
    """Stage output files; they replace their targets together when the block ends without error.

    `stage(path, data)` writes `data` (bytes, an iterable of bytes, or a
    callable `write(p)` writing the file at `p`; see `lepp.io.stage_file`)
    to an unnamed file in `path`'s folder. When the block ends they are
    committed in order (`lepp.io.commit_files`); on an error every staged
    file is dropped and the targets are untouched.
    """
    from ..io import commit_files, discard_file, stage_file

    staged = []

    def stage(path, data) -> None:
        staged.append(stage_file(path, data))

    try:
        yield stage
    except BaseException:
        for s in staged:
            discard_file(s)
        raise
    commit_files(staged)


# -- lepp mesh --------------------------------------------------------------


def _mesh_arguments(p: argparse.ArgumentParser) -> None:
    from ._domain import add_domain_arguments

    add_input_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT.off",
                   help="polygon mesh: .off, .vtu (ParaView), .vtk, .ply, .obj (meshio, with per-polygon cell data "
                        "where the format has it); with --cells triangle also .msh, .stl...")
    p.add_argument("--cells", choices=("polygon", "triangle"), default="polygon",
                   help="cells of the output: one per polygon (default), or the triangles, each with its "
                        "polygon's data (for formats that hold triangles only: gmsh .msh, .stl...)")
    p.add_argument("--stats", metavar="STATS.json", help="also write counts and per-phase times (JSON)")
    p.add_argument("--repair", choices=REPAIR_NAMES, default="max-area",
                   help="barrier-edge repair criterion (default max-area, the paper's)")
    add_domain_arguments(p)


def _mesh_warm_up(repair: str) -> Callable[[int, int], None]:
    """`work(T, V)`: trace and load (or compile) `lepp.mesh`'s kernels for the shapes `mesh` will pad to.

    Runs `mesh` on a small Delaunay triangulation padded to those shapes; the
    few stages whose shapes depend on the data itself load later, when used.
    """

    def work(T: int, V: int) -> None:
        import numpy as np

        from ..polygons import mesh
        from ..triangulation import Triangulation, fine_bucket_size

        small = Triangulation.from_points(np.random.default_rng(0).random((400, 2)))
        mesh(small.pad(fine_bucket_size(T), fine_bucket_size(V)), repair=repair, pad=False)

    return work


@command("mesh", help="polygon mesh of terminal-edge regions (OFF)", arguments=_mesh_arguments)
def mesh_command(args: argparse.Namespace, ui: UI) -> int:
    from ..io import check_outputs, mesh_format

    check_input(args)
    check_outputs({"-o": args.output, "--stats": args.stats}, input_files(args.input), formats={"-o": "mesh"},
                  cells=args.cells)
    args.mesh_format = mesh_format(args.output, args.cells)
    own_off = args.mesh_format == "off" and args.cells == "polygon"  # lepp's OFF writer, not meshio's
    with ui.phase(f"reading {os.path.basename(args.input)}" if args.random is None else "generating points"):
        data, source = load_input(args, warm_up=_mesh_warm_up(args.repair), vertex_text=own_off)
    if args.own_process and _num_points(data) >= HUGE_PAGES_MIN_POINTS:
        huge_pages(True)  # for the triangulation and the mesh of a large file (lepp._accel)
    try:
        return _mesh_and_write(args, ui, data, source)
    finally:
        if args.vertex_text is not None:
            args.vertex_text.close()


def _started_as_lepp() -> bool:
    """Whether this process was started as the `lepp` program (its script, or `python -m lepp`): only then does
    starting it again with the same command line repeat nothing but lepp (a script of the user's that calls
    `main()` would run again from its start)."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    return os.path.basename(sys.argv[0]) in ("lepp", "lepp.exe") or getattr(spec, "name", None) == "lepp.__main__"


def _announced_points(args: argparse.Namespace) -> int:
    """The number of points the input announces before it is read: `--random N`, the header of a `.node`
    file, or the shape in a `.npy` file's header (0 where unknown)."""
    if getattr(args, "random", None) is not None:
        return args.random
    path = getattr(args, "input", None)
    if not isinstance(path, str):
        return 0
    if path.lower().endswith(".node"):  # as `load_input` tells a `.node` file
        from ._background_read import _header

        head = _header(path, 1)
        return head[0] if head else 0
    if path.lower().endswith(".npy"):
        from ..io import npy_header

        try:
            with open(path, "rb") as f:
                shape, _ = npy_header(f, path)
        except (OSError, ValueError):  # (the reader explains, later)
            return 0
        return int(shape[0]) if len(shape) == 2 else 0
    return 0


def _num_points(data) -> int:
    """The number of points of `load_input`'s data (a point array or a `Triangulation`)."""
    return int(data.num_points if hasattr(data, "num_points") else len(data))


def _mesh_and_write(args: argparse.Namespace, ui: UI, data, source: dict) -> int:
    from ..io import mesh_stats, off_file_chunks, stats_json, write_mesh
    from ..polygons import mesh

    def progress(phase: str):  # points go to mesh() as they are: it keeps one copy of their triangulation
        return ui.phase("triangulating" if phase == "triangulate" else f"meshing ({phase})")

    m = mesh(data, repair=args.repair, triangulator=args.triangulator, progress=progress)
    seconds = {"startup": ui.times.get("startup", 0.0)}
    seconds["read"] = sum(v for k, v in ui.times.items() if k.startswith(("reading", "generating")))
    seconds.update(m.timings)
    seconds["triangulate"] = ui.times.get("triangulating", 0.0)
    seconds["mesh"] = sum(v for k, v in ui.times.items() if k.startswith("meshing"))  # labels_regions + repair + boundary
    with stage_outputs() as stage:
        with ui.phase("writing " + os.path.basename(args.output)):
            if args.mesh_format == "off" and args.cells == "polygon":
                text = args.vertex_text.result() if args.vertex_text is not None else None
                stage(args.output, off_file_chunks(m, text))
            else:
                domain = getattr(args, "domain", None)
                stage(args.output, lambda path: write_mesh(path, m, domain=domain, cells=args.cells,
                                                           file_format=args.mesh_format))
        seconds["write_off"] = ui.times["writing " + os.path.basename(args.output)]
        seconds["total"] = time.perf_counter() - ui.t_start + seconds["startup"]
        counts = m.counts()
        if args.stats:
            stats = mesh_stats(m, {"seconds": seconds, **source, "output": args.output})
            stats["seconds"] = {k: stats["seconds"][k] for k in seconds}  # phase order
            stage(args.stats, stats_json(stats))
    if not ui.quiet:
        sizes = m.sizes
        print(f"{counts['vertices']} points, {counts['triangles']} triangles, "
              f"{counts['terminal_edge_regions']} terminal-edge regions, {counts['barrier_edge_tips']} "
              f"barrier-edge tips -> {counts['polygons']} polygons "
              f"({sizes.mean() if sizes.size else 0:.2f} edges on average, repair {m.repair}) "
              f"in {seconds['total']:.2f} s: {args.output}")
    return 0


# -- main -------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _seconds_since_process_start() -> float:
    """Wall time since this process started (Linux; 0 elsewhere)."""
    try:
        with open("/proc/self/stat") as f:
            start = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            up = float(f.read().split()[0])
        return max(0.0, up - start / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return 0.0


def _enable_kernel_caches() -> bool:
    """Turn on the caches of compiled kernels (see the module docstring); True if on. Imports JAX."""
    from .._accel import executable_cache

    if os.environ.get("LEPP_NO_COMPILE_CACHE", "") not in ("", "0"):
        return False
    folder = os.environ.get("LEPP_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "lepp")
    return executable_cache(folder) is not None


def _load_subcommand_modules() -> None:
    from .. import cli

    for info in pkgutil.iter_modules(cli.__path__):
        if info.name.startswith("_cmd_"):
            try:
                importlib.import_module(f"lepp.cli.{info.name}")
            except Exception as e:  # a broken plug-in must not take `lepp mesh` down
                sys.stderr.write(f"lepp: warning: subcommand module {info.name} failed to load: {e}\n")


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The `lepp` parser: every subcommand with its options, or, given the `argv` it will parse, only the options
    of the subcommand `argv` names (the others are listed by name): some options import JAX to list their
    choices (`lepp quality --metric`), and `lepp --help` or `lepp mesh ...` are parsed before JAX is imported."""
    from .._version import __version__

    _load_subcommand_modules()
    parser = _Parser(prog="lepp", description="Polygon meshes from terminal-edge regions (Polylla).")
    parser.add_argument("--version", action="version", version=f"lepp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    named = None if argv is None else next((a for a in argv if not a.startswith("-")), None)
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        if argv is None or cmd.name == named:
            cmd.arguments(p)
        p.add_argument("-v", "--verbose", action="store_true", help="log every phase with its time on stderr")
        p.add_argument("-q", "--quiet", action="store_true", help="no summary, no progress")
    return parser


def main(argv: list[str] | None = None, *, early=None) -> int:
    """Run `lepp` with `argv`; returns the exit status.

    Without `argv` (the program itself: the `lepp` script, `python -m lepp`)
    it reads `sys.argv[1:]` and, once done, ends the process with `os._exit`
    after flushing stdout and stderr: interpreter teardown (freeing the
    arrays, JAX's backend, modules) takes 0.3-0.6 s after a 1e6-point mesh and
    does nothing useful (outputs are closed and renamed by then). `early`:
    the reader `lepp.cli.main` started before importing this module
    (`lepp.cli._background_read.start_early`); stopped here unless the
    command reads its files.
    """
    try:
        rc = _run(argv, early)
    finally:
        if early is not None:
            early.close()
    if argv is None:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os._exit(rc)
    return rc


def _run(argv: list[str] | None, early=None) -> int:
    words = sys.argv[1:] if argv is None else argv
    parser = build_parser(words)
    args = parser.parse_args(words)
    args.own_process = argv is None  # the program itself: it may fork a reader (lepp.cli._background_read)
    args.early_reader = early
    if args.own_process:  # process-wide settings: only in lepp's own process (lepp._accel)
        if _started_as_lepp() and _announced_points(args) >= HUGE_PAGES_MIN_POINTS:
            if early is not None:  # (it is not started for such inputs) a new start must not leave it behind
                early.close()
            restart_with_malloc_huge_pages()  # returns where it is set already or cannot be
        huge_pages(getattr(args, "random", None) is not None and args.random >= HUGE_PAGES_MIN_POINTS)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    ui = UI(verbose=args.verbose, quiet=args.quiet)
    try:
        import jax  # noqa: F401  (every subcommand needs it: imported once the arguments are parsed, in "startup")

        ui.t_start = time.perf_counter()
        ui.times["startup"] = _seconds_since_process_start()
        cached = _enable_kernel_caches()
        with xla_log_filtered() if cached else contextlib.nullcontext():
            return COMMANDS[args.command].run(args, ui) or 0
    except KeyboardInterrupt:
        sys.stderr.write("lepp: interrupted\n")
        return 130
    except BrokenPipeError:  # (outputs are regular files: check_outputs) the reader of stdout stopped reading
        with contextlib.suppress(OSError, ValueError):  # what is still buffered for it goes nowhere
            fd = sys.stdout.fileno()
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, fd)
            os.close(null)
        return EXIT_PIPE
    except (Exception, SystemExit) as e:  # SystemExit: a dependency's sys.exit
        status, line = _error_line(e, args)
        if status == EXIT_BUG and args.verbose:
            traceback.print_exception(e, file=sys.stderr)
        sys.stderr.write(line + "\n")
        return status
    finally:
        ui.close()


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split())


def _source(args: argparse.Namespace) -> str:
    """The input of the command, for messages: its path, or `--random N`."""
    path = getattr(args, "input", None) or getattr(args, "mesh", None)
    if path:
        return path
    return f"--random {args.random}" if getattr(args, "random", None) is not None else f"lepp {args.command}"


def _error_line(e: BaseException, args: argparse.Namespace) -> tuple[int, str]:
    """`(exit status, one line)` for an exception out of a subcommand.

    Errors a user can cause give status 2 and `lepp: error: ...`: `CLIError`,
    `ValueError`, `OSError` (as `FILE: reason`), lepp's `KernelError`, a
    `MemoryError` and scipy's `QhullError` (its first line, naming the
    input). Anything else is an internal error: status 1.
    """
    from ..errors import KernelError

    if isinstance(e, (CLIError, ValueError, OSError, KernelError)):  # MeshError is a KernelError
        msg = _one_line(e) or type(e).__name__
        if isinstance(e, OSError) and e.filename and e.strerror:
            msg = f"{e.filename}: {e.strerror}"
        return EXIT_INPUT, f"lepp: error: {msg}"
    if isinstance(e, MemoryError):
        return EXIT_INPUT, f"lepp: error: {_source(args)}: not enough memory ({_one_line(e) or 'MemoryError'})"
    spatial = sys.modules.get("scipy.spatial")
    if spatial is not None and isinstance(e, getattr(spatial, "QhullError", ())):
        first = next((line.strip() for line in str(e).splitlines() if line.strip()), "QhullError")
        return EXIT_INPUT, f"lepp: error: {_source(args)}: Qhull cannot triangulate the points: {first}"
    if isinstance(e, SystemExit):
        what = f"a dependency called sys.exit({e.code!r})"
    else:
        what = f"{type(e).__name__}: {_one_line(e)}" if _one_line(e) else type(e).__name__
    hint = "" if args.verbose else "; -v shows the traceback"
    return EXIT_BUG, (f"lepp: internal error: {what} (a bug in lepp: please report it with the command that "
                      f"gave it{hint})")
