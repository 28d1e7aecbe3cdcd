"""Output paths given on the command line, checked before any work is done: a file must not be a
folder, its folder must exist (a typo must not create `/nonexistent`) and be writable (a
read-only folder is one line before the solve, not a traceback after it); written files get the
ordinary mode (0666 less the umask), as `open()` would give them.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import InputError


def writable_dir(folder: Path) -> str | None:
    """None when files can be created in `folder` (an existing folder), else why not. After
    os.access (the permission bits; it says yes to root everywhere but on a read-only mount)
    a real test: a hidden empty file created and removed at once, which also meets ACLs, a
    full file system's inode table and the like."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return "is not writable"
    try:
        fd, name = tempfile.mkstemp(prefix=".rrs3bench-write-test.", dir=folder)
    except OSError as exc:
        return f"is not writable ({exc.strerror or exc})"
    os.close(fd)
    os.unlink(name)
    return None


def _check_writable(folder: Path, arg: str, flag: str) -> None:
    why = writable_dir(folder)
    if why is not None:
        shown = f"the folder {str(folder)!r}" if str(folder) != "." else "the current folder"
        raise InputError("command line", flag, f"cannot write {arg!r}: {shown} {why}")


def _check_parent(parent: Path, arg: str, flag: str) -> None:
    """The folder `arg` goes in: it exists, is a folder, is writable."""
    if parent.exists() and not parent.is_dir():
        raise InputError("command line", flag, f"cannot write {arg!r}: {str(parent)!r} is a "
                         "file, not a folder")
    if not parent.is_dir():
        raise InputError("command line", flag, f"the folder {str(parent)!r} of {arg!r} does "
                         "not exist (create it first)")
    _check_writable(parent, arg, flag)


def output_file(arg: str, flag: str) -> Path:
    """A file to write: not an existing folder, in a folder that exists and is writable."""
    p = Path(arg)
    if p.is_dir():
        raise InputError("command line", flag, f"{arg!r} is a folder; give a file name "
                         f"(e.g. {str(p / 'out.json')!r})")
    _check_parent(p.parent, arg, flag)
    return p


def output_tree(arg: str, flag: str) -> Path:
    """A folder to write into that may be made with its parents (a campaign store): not a file,
    and its nearest existing ancestor a writable folder."""
    p = Path(arg)
    if p.exists() and not p.is_dir():
        raise InputError("command line", flag, f"{arg!r} exists and is not a folder")
    base = p
    while not base.exists():
        base = base.parent
    if not base.is_dir():
        raise InputError("command line", flag, f"cannot write {arg!r}: {str(base)!r} is a "
                         "file, not a folder")
    _check_writable(base, arg, flag)
    return p


def output_dir(arg: str, flag: str) -> Path:
    """A folder to write into: an existing writable folder, or a new one inside an existing
    writable folder."""
    p = Path(arg)
    if p.exists() and not p.is_dir():
        raise InputError("command line", flag, f"{arg!r} exists and is not a folder")
    if not p.exists():
        _check_parent(p.parent, arg, flag)
    else:
        _check_writable(p, arg, flag)
    return p
