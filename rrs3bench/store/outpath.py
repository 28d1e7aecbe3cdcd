"""Output paths given on the command line, checked before any work is done: a file must not be a
folder and its folder must exist (a typo must not create `/nonexistent`); written files get the
ordinary mode (0666 less the umask), as `open()` would give them.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError


def output_file(arg: str, flag: str) -> Path:
    """A file to write: not an existing folder, in a folder that exists."""
    p = Path(arg)
    if p.is_dir():
        raise InputError("command line", flag, f"{arg!r} is a folder; give a file name "
                         f"(e.g. {str(p / 'out.json')!r})")
    parent = p.parent
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        raise InputError("command line", flag, f"the folder {str(parent)!r} of {arg!r} {what} "
                         "(create it first)")
    return p


def output_dir(arg: str, flag: str) -> Path:
    """A folder to write into: an existing folder, or a new one inside an existing folder."""
    p = Path(arg)
    if p.exists() and not p.is_dir():
        raise InputError("command line", flag, f"{arg!r} exists and is not a folder")
    if not p.exists() and not p.parent.is_dir():
        raise InputError("command line", flag, f"the folder {str(p.parent)!r} of {arg!r} does "
                         "not exist (create it first)")
    return p

