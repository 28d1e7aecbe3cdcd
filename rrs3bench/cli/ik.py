"""`rrs3bench ik CASE --w ... | --pose ...`: inverse kinematics, each kind's inputs per branch."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ..errors import InputError
from .options import CASE_HELP, load_case_arg

if TYPE_CHECKING:
    import numpy as np


def add_command(sub) -> None:
    k = sub.add_parser("ik", help="inverse kinematics: the inputs (q, d or h) that place C1..C3")
    k.add_argument("case", help=CASE_HELP + "; a mechanism case")
    g = k.add_mutually_exclusive_group(required=True)
    g.add_argument("--w", metavar="w1,...,w9", help="the nine coordinates of C1, C2, C3")
    g.add_argument("--pose", metavar="cx,cy,cz,roll,pitch,yaw",
                   help="platform centre and roll/pitch/yaw in degrees")
    k.set_defaults(func=cmd_ik)


def _floats(text: str, n: int, field: str) -> np.ndarray:
    import numpy as np

    try:
        vals = [float(x) for x in text.replace(" ", "").split(",") if x != ""]
    except ValueError:
        raise InputError("command line", field, f"{text!r} is not a list of numbers") from None
    if len(vals) != n or not np.all(np.isfinite(vals)):
        raise InputError("command line", field, f"needs {n} finite numbers, got {len(vals)}")
    return np.array(vals)


def cmd_ik(args: argparse.Namespace) -> int:
    from ..mechanisms.kinematics import (
        UnreachableError,
        inverse_kinematics,
        platform_points,
        rotation_rpy,
    )
    case = load_case_arg(args.case)
    if not case.is_mechanism:
        raise InputError(case.file, "geometry", "ik needs a mechanism case")
    mech = case.mechanism
    if args.w is not None:
        w = _floats(args.w, 9, "--w")
    else:
        p = _floats(args.pose, 6, "--pose")
        w = platform_points(mech, p[:3], rotation_rpy(*p[3:]))
    try:
        q = inverse_kinematics(mech, w)
    except UnreachableError as exc:
        raise InputError("command line", "--w" if args.w is not None else "--pose",
                         f"unreachable for case {case.name!r}: {exc}") from None
    print(f"case {case.name} ({mech.kind}): inputs that place C1..C3 at "
          f"w = [{', '.join(f'{x:.12g}' for x in w)}]")
    kind = mech.kind_object
    units = [unit for unit, _ in kind.input_columns(0.0)]
    nb = q.shape[1]
    heads = [f"{kind.input_symbol}" + (f" branch {b + 1}" if nb > 1 else "") + f" ({unit})"
             for unit in units for b in range(nb)]
    print(f"{'limb':<5} " + " ".join(f"{h:>22}" for h in heads))
    for i in range(3):
        cols = [dict(kind.input_columns(x)) for x in q[i]]
        print(f"{i + 1:<5} " + " ".join(f"{cols[b][unit]:>22.14f}"
                                        for unit in units for b in range(nb)))
    return 0
