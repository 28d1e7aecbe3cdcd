"""`rrs3bench import FILE -o CASE.toml [--name N] [--source TEXT] [--readme READ_ME]
[--note TEXT]`: a PHCpack file as the equivalent TOML case (rrs3bench.model.phccase).

The case is validated (loaded back) before anything is written, and written whole or not at
all; a bad file is one line naming the file and the line, exit 2.
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

from ..errors import InputError
from ..store.atomic import write_text_atomic


def add_command(subparsers) -> None:
    p = subparsers.add_parser("import", help="convert a PHCpack file into a TOML case")
    p.add_argument("file", help="a file in PHCpack's format")
    p.add_argument("-o", "--output", required=True, metavar="CASE.toml",
                   help="the case file to write (its folder must exist)")
    p.add_argument("--name", help="the case's name (default: the file's name)")
    p.add_argument("--source", help="where the file comes from (repository, path, commit)")
    p.add_argument("--readme", metavar="READ_ME", help="PHCpack's Demo READ_ME: take n, D, bz, "
                   "bs, mv, #sols from its table and note where the file disagrees")
    p.add_argument("--note", action="append", default=[], help="a note on the published "
                   "counts (repeatable)")
    p.set_defaults(func=cmd_import)


def build_case_text(args: argparse.Namespace) -> str:
    """The TOML text of the case (validated)."""
    from ..model.case import case_from_data
    from ..model.phccase import case_data, disagreements, readme_counts, to_toml
    from ..model.phcfile import read_phc

    path = Path(args.file)
    if not path.is_file():
        raise InputError(args.file, None, "no such file")
    pf = read_phc(path, str(path))
    name = args.name or path.name
    source = args.source or f"PHCpack file {path.name}"
    notes = list(args.note)
    counts = None
    if args.readme:
        try:
            table_text = Path(args.readme).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(args.readme, None, f"cannot read: {exc}") from None
        counts = readme_counts(table_text, path.name)
        if counts is None:
            raise InputError(args.readme, None, f"no row for {path.name!r} in its table")
        stated = {"n": len(pf.variables), **pf.counts}
        if not pf.generating:
            stated["sols"] = len(pf.solutions)
        notes = disagreements(stated, counts) + notes
    if not pf.has_solutions and notes:
        raise InputError(args.file, None, "--note and --readme need a solution section")
    data = case_data(pf, name, source, counts=counts, note="; ".join(notes) or None)
    text = to_toml(data)
    case_from_data(tomllib.loads(text), file=args.output)
    return text


def cmd_import(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if out.suffix.lower() != ".toml":
        raise InputError("command line", "-o", f"{args.output!r}: the case file must end in "
                         f".toml")
    from ..store.outpath import output_file

    output_file(args.output, "-o")
    text = build_case_text(args)
    write_text_atomic(out, text)
    print(f"wrote {out}", file=sys.stderr)
    return 0
