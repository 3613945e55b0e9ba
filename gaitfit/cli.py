"""The `gaitfit` command line: one subcommand per module in `gaitfit.commands`.

Each command module defines `HELP` (one line), `add_arguments(parser)` and
`run(args) -> int`. Command modules import heavy libraries (jax, cv2, matplotlib, hid)
inside `run`, so `gaitfit --help` answers at once.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

import gaitfit
import gaitfit.commands


def _command_modules():
    for info in sorted(pkgutil.iter_modules(gaitfit.commands.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            yield info.name, importlib.import_module(f"gaitfit.commands.{info.name}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gaitfit", description=gaitfit.__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gaitfit {gaitfit.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in _command_modules():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except (FileNotFoundError, IsADirectoryError, ValueError) as exc:
        print(f"gaitfit {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `gaitfit pulses --json | head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"gaitfit {args.command}: interrupted", file=sys.stderr)
        return 130
