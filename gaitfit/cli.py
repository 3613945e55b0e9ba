"""The `gaitfit` command line: one subcommand per module in `gaitfit.commands`.

Each command module defines `HELP` (one line), `add_arguments(parser)` and
`run(args) -> int`. Command modules import heavy libraries (jax, cv2, matplotlib, hid)
inside `run`, so `gaitfit --help` answers at once.

Exit codes (the only ones `main` returns; README "Exit codes"):

    0    ok: the answer passed its checks
    1    ran, but the answer is untrusted (lack of fit, --allow-implausible, a failed runner),
         or an internal error (a bug: its traceback is printed)
    2    bad input or usage: a one-line message names the file or option
    130  interrupted (Ctrl-C); no partial output is left under a result's name

Before returning, `main` stops and joins gaitfit's background threads (the executable
cache's prefetch) and flushes the output streams, so the interpreter's exit cannot abort
with another code (a thread inside XLA at teardown aborts with 134).
"""
from __future__ import annotations

import argparse
import atexit
import importlib
import os
import pkgutil
import signal
import sys
import traceback

import gaitfit
import gaitfit.commands
from gaitfit.interrupt import watch_interrupts
from gaitfit.path_guard import clear_inputs

EXIT_OK, EXIT_UNTRUSTED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_CODES = (EXIT_OK, EXIT_UNTRUSTED, EXIT_BAD_INPUT, EXIT_INTERRUPTED)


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
        p.set_defaults(_run=module.run, _options={a.dest: (a.option_strings or [a.dest])[0] for a in p._actions})
    return parser


def _error(command: str, text: str) -> None:
    print(f"gaitfit {command}: error: {text}", file=sys.stderr)


def _run_command(args) -> int:
    """The command's own exit code (0, 1 or 2), or the code of how it ended."""
    try:
        code = int(args._run(args) or 0)
    except KeyboardInterrupt:
        print(f"gaitfit {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `gaitfit pulses --json | head`: the reader has what it wanted
        return EXIT_OK
    except UnicodeDecodeError as exc:  # a reader that did not name its file: say what the bytes were
        _error(args.command, f"a file is not UTF-8 text ({exc.reason} at byte {exc.start}); "
                             f"check the file given ({' '.join(sys.argv[2:]) or args.command})")
        return EXIT_BAD_INPUT
    except (ValueError, OSError) as exc:  # InputError, missing or unreadable files, full disks
        _error(args.command, str(exc))
        return EXIT_BAD_INPUT
    except Exception:
        traceback.print_exc()
        _error(args.command, "internal error (a bug in gaitfit: please report it with the traceback above)")
        return EXIT_UNTRUSTED
    return code if code in EXIT_CODES else EXIT_UNTRUSTED


def stop_background() -> None:
    """Stop and join gaitfit's background threads (only those of modules already imported)."""
    aot = sys.modules.get("gaitfit._aot")
    if aot is not None:
        aot.stop_prefetch()


def _flush_streams() -> None:
    """Flush stdout/stderr now; a closed pipe (`| head`) is pointed at /dev/null so the
    interpreter's own flush at exit cannot fail (exit 120)."""
    for name in ("stdout", "stderr"):
        stream = getattr(sys, name)
        try:
            stream.flush()
        except (BrokenPipeError, ValueError, OSError):
            try:
                os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
            except (OSError, ValueError):
                pass


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_BAD_INPUT
    clear_inputs()                        # inputs are per command (tests run several in one process)
    if argv is None:                      # the program itself: Ctrl-C ends it even inside a long C call
        watch_interrupts(args.command)
    try:
        code = _run_command(args)
    except KeyboardInterrupt:             # a second Ctrl-C while reporting the first
        code = EXIT_INTERRUPTED
    try:
        stop_background()
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    _flush_streams()
    if argv is None:                      # the program itself (not a caller's main([...])): a Ctrl-C during the
        signal.signal(signal.SIGINT, signal.SIG_IGN)    # interpreter's teardown must not turn `code` into -2
        if code == EXIT_INTERRUPTED:
            _exit_without_teardown(code)
    return code


def _exit_without_teardown(code: int) -> None:
    """End the program after a Ctrl-C without the interpreter's module teardown: a JAX compile or
    dispatch thread interrupted mid-work can crash while Python frees the modules under it (`simulate`
    and `fit` ended with SIGSEGV, -11, after printing "interrupted"). Exit handlers still run and the
    streams are flushed; outputs are written atomically, so nothing partial is left."""
    atexit._run_exitfuncs()
    _flush_streams()
    os._exit(code)
