"""Files written whole or not at all: a temporary file in the target's folder, then a rename
(os.replace is atomic within one file system). Every writer of the toolkit goes through here:
result JSON, CSV, imported cases, reports and their figures, campaign store parts."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def ordinary_mode(path: str | Path) -> None:
    """mkstemp makes files 0600; give an output file 0666 less the umask."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def temp_beside(path: str | Path, suffix: str = "") -> Path:
    """A new empty temporary file (ordinary mode) in the folder of `path`, to be renamed onto
    it (or onto a sibling) by `publish`; hidden by a leading dot."""
    p = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent)
    os.close(fd)
    ordinary_mode(name)
    return Path(name)


def publish(tmp: str | Path, path: str | Path, fsync: bool = False) -> None:
    """Rename a finished temporary file onto its target (after an fsync when asked: campaign
    stores must survive a SIGKILL of the writer or a crash of the machine)."""
    if fsync:
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
    os.replace(tmp, path)


def write_atomic(path: str | Path, write: Callable[[Path], None], fsync: bool = False,
                 suffix: str = "") -> None:
    """`write(tmp)` fills a temporary file beside `path`, which then replaces `path`; on any
    error (or interruption) the temporary file is removed and `path` is untouched. Only a
    SIGKILL leaves the temporary file (named .NAME.XXXX<suffix>) behind."""
    tmp = temp_beside(path, suffix)
    try:
        write(tmp)
        publish(tmp, path, fsync)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    """A text file (UTF-8) written whole or not at all; the folder must exist (the commands
    check it first, rrs3bench.store.outpath)."""
    write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
