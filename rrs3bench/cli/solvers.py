"""`rrs3bench solvers [--all]`: the registered solvers, available or not, and why."""

from __future__ import annotations

import argparse


def add_command(sub) -> None:
    v = sub.add_parser("solvers", help="list the solvers, available or not, and why")
    v.add_argument("--all", action="store_true",
                   help="also the test-only solvers (they exercise the worker isolation)")
    v.set_defaults(func=cmd_solvers)


def cmd_solvers(args: argparse.Namespace) -> int:
    from ..solve import registry

    hidden = 0
    for e in registry.entries().values():
        if e.cls is not None and e.cls.test_only and not args.all:
            hidden += 1
            continue
        why = e.availability()
        state = "available" if why is None else "unavailable"
        role = "" if e.default else " [not in the default set]"
        summary = e.cls.summary if e.cls is not None else ""
        print(f"{e.name:<18} {state:<12} {summary}{role}")
        if why:
            print(f"{'':<18} why: {why}")
        elif e.cls is not None and e.cls.options:
            opts = ", ".join(f"{k}={o.default!r}" for k, o in e.cls.options.items())
            print(f"{'':<18} options: {opts}")
    if hidden:
        print(f"({hidden} test-only solvers not shown: `rrs3bench solvers --all`)")
    return 0
