"""The `rrs3bench` command (design.md § Command line): one module per subcommand (COMMANDS), each
with `add_command(subparsers)`. Bad input: one line on stderr, exit 2.

Nothing here imports a backend: solvers run in workers (rrs3bench.solve.isolate), so stdout carries
only what the command means to print. Importing this module loads nothing else (the subcommand
modules load with the parser, and import NumPy, SymPy and the rest only when their command runs:
`--version` and a bad argument answer at once): the `rrs3bench` script imports it, and so does
every Dask worker that `campaign run` starts from the script.

What a user can get wrong ends in one line on stderr and exit status 2, never a traceback: an
InputError, an OSError on a user's path (a full disk, a folder that became read-only), a closed
pipe (`rrs3bench solve ... | head -3` exits quietly); an InputWarning is one line and the
command goes on.
"""

from __future__ import annotations

import argparse
import atexit
import errno
import importlib
import os
import sys
import warnings
from collections.abc import Sequence
from typing import NoReturn

from ..errors import InputError, InputWarning

#: Every subcommand module, in the order `rrs3bench --help` lists them: each adds its parser.
COMMANDS = ("solve", "system", "ik", "solvers", "report", "compare", "golden", "bench",
            "import_case", "campaign")


def _version() -> str:
    from .. import __version__
    return __version__


def build_parser() -> argparse.ArgumentParser:
    from .options import Parser

    p = Parser(prog="rrs3bench", description="Cross-validate solvers of the forward kinematic "
                "problem of 2R1T parallel manipulators (3-RRS, 3-RPS, 3-PRS) and of any square "
                "polynomial system.")
    p.add_argument("--version", action="version", version=f"rrs3bench {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    for name in COMMANDS:
        importlib.import_module(f"{__package__}.{name}").add_command(sub)
    return p


#: OSErrors that are the user's files or disk, not a bug (with or without a file name).
_PATH_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EDQUOT,
                errno.ENOENT, errno.ENOTDIR, errno.EISDIR}


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """InputWarnings as one line (`rrs3bench: warning: FILE: FIELD: ...`), once each (a case
    is validated again when its runs come back); others as Python shows them."""
    if isinstance(message, InputWarning):
        if str(message) not in _shown:
            _shown.add(str(message))
            print(f"rrs3bench: warning: {message}", file=sys.stderr)
    else:
        _python_show_warning(message, category, filename, lineno, file, line)


_python_show_warning = warnings.showwarning
_shown: set[str] = set()


def _quiet_stdout() -> None:
    """The reader of stdout went away (`| head`): what is still buffered goes nowhere, so that
    neither this command nor the interpreter's exit reports a BrokenPipeError."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """The command: its exit status. Run as the `rrs3bench` command (argv None) it does not
    return but leaves through _leave, unless a profiler or tracer (cProfile, a debugger) is
    watching: they write their results after the command returns."""
    if argv is None:
        code = _main(sys.argv[1:])
        if sys.getprofile() is None and sys.gettrace() is None:
            _leave(code)
        return code
    return _main(list(argv))


def _leave(code: int) -> NoReturn:
    """Exit with `code` once stdout, stderr and the atexit handlers (temporary folders,
    Dask's clients) are done, without the interpreter's teardown of every module and of the
    libraries' thread pools (pyarrow, distributed, SymPy), a noticeable part of a short
    command's wall clock (docs/benchmarks.md). Every file the command writes is closed
    (and renamed into place) before its function returns."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    atexit._run_exitfuncs()
    os._exit(code)


def _start_campaign_workers_early(args: list[str]) -> None:
    """`campaign run` without --scheduler: start the forkserver its workers fork from before
    the parser's imports, so that its imports overlap more of this process's."""
    if args[:2] == ["campaign", "run"] and not any(a.startswith("--scheduler") for a in args):
        from ..campaign.forkserver import start_early

        start_early()


def _start_solve_workers_early(args: list[str]) -> None:
    """Commands that solve in workers: start the zygote they fork from (rrs3bench.solve.zygote)
    before the parser's imports, so that its imports overlap this process's."""
    if args[:1] in (["solve"], ["report"], ["golden"], ["bench"]) and "-h" not in args \
            and "--help" not in args:
        from ..solve.zygote import zygote

        zygote()


def _main(args_list: list[str]) -> int:
    if args_list == ["--version"]:      # at once: no subcommand module is needed for it
        print(f"rrs3bench {_version()}")
        return 0
    _start_campaign_workers_early(args_list)
    _start_solve_workers_early(args_list)
    args = build_parser().parse_args(args_list)
    warnings.showwarning = _show_warning
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()              # a closed pipe shows here, not at the exit
        return code
    except InputError as exc:
        print(f"rrs3bench: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        _quiet_stdout()
        return 141                      # 128 + SIGPIPE, as `yes | head` gives
    except OSError as exc:
        # A user's path that could not be written or read although it was checked (a disk
        # that filled up, a folder made read-only meanwhile): one line, nothing half-written
        # (rrs3bench.store.atomic removes its temporary file). Other OSErrors are bugs.
        if exc.filename is None and exc.errno not in _PATH_ERRNOS:
            raise
        where = exc.filename if exc.filename is not None else "output"
        print(f"rrs3bench: error: {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # Workers are killed and temporary files removed on the way here (isolate, the atomic
        # writers); the interpreter's own shutdown with SymPy and matplotlib loaded takes 1-2 s
        # on a busy machine, so the command itself leaves at once (_leave).
        print("rrs3bench: interrupted", file=sys.stderr)
        return 130
