"""The ``windshear`` command line.

Each sub-command lives in a module of this package (``studies/cli/<command>.py``) exposing
``register(subparsers)``; the module sets ``func`` on its parser. The registry
:data:`COMMANDS` names each command's module and one-line summary, so that the parser is
built with only the module of the command that runs: ``windshear --help`` and ``--version``
import neither python-control nor matplotlib. Input errors
(:class:`aero.errors.WindshearError`) print one clear line and exit with status 2, as do
usage errors; a traceback means a bug.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import re
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

from aero import __version__
from aero.errors import WindshearError


@dataclass(frozen=True)
class Command:
    """One sub-command: its name, the module that registers it and its ``--help`` line."""

    name: str
    module: str
    summary: str


#: The sub-commands, in the order ``--help`` lists them. A module may register several
#: (``studies.cli.lateral``: lateral, sweep, modemap); its parsers must use these summaries
#: (a test checks it).
COMMANDS: tuple[Command, ...] = (
    Command(
        "report",
        "studies.cli.report",
        "reproduce the paper: every study, one HTML page with figures and tables",
    ),
    Command(
        "coefficients",
        "studies.cli.coefficients",
        "wind-shear and conventional aerodynamic coefficients of one aircraft",
    ),
    Command(
        "encounter",
        "studies.cli.encounter",
        "fixed glide path through a microburst: shear moments and control authority",
    ),
    Command("lateral", "studies.cli.lateral", "baseline lateral eigenvalues and calibration"),
    Command("sweep", "studies.cli.lateral", "eigenvalues over one wind gradient"),
    Command("modemap", "studies.cli.lateral", "mode structure over two wind gradients"),
    Command(
        "path-modes",
        "studies.cli.path_modes",
        "lateral modes frozen at every point of an encounter path",
    ),
    Command(
        "path-stability",
        "studies.cli.path_stability",
        "stability along the flown path: time-varying decay, checked by nonlinear flights",
    ),
    Command(
        "campaign",
        "studies.cli.campaign",
        "many encounters over a designed set of cases, on Dask, results in a Zarr store",
    ),
    Command(
        "simulate",
        "studies.cli.simulate",
        "fly the approach through a wind field, closed loop, with each term set",
    ),
    Command(
        "benchmark",
        "studies.cli.benchmark",
        "published optimal-control benchmarks solved with the project's CasADi stack",
    ),
    Command(
        "worst-case",
        "studies.cli.worst_case",
        "the microburst cell that maximises a hazard within physical bounds",
    ),
    Command(
        "export",
        "studies.cli.export",
        "the wind-shear terms for a flight simulator (a JSBSim system file), or a wind "
        "field for OpenFAST and SHARPy (a TurbSim .bts file)",
    ),
)


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (and exit status 2), and which
    reads ``-1e6`` as a number, not an option (Python < 3.13 takes only ``-1`` and ``-1.5``
    for numbers, so ``--from -1e6`` said "expected one argument")."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message: str):
        self.exit(2, f"windshear: error: {message} (see `{self.prog} --help`)\n")


def _selected(argv: Sequence[str]) -> str | None:
    """The sub-command named on the command line (the top-level options take no value)."""
    for token in argv:
        if token == "--":
            return None
        if not token.startswith("-"):
            return token
    return None


def build_parser(
    argv: Sequence[str] | None = None, *, load_all: bool = False
) -> argparse.ArgumentParser:
    """The ``windshear`` parser, with the full parser of the command in ``argv`` only.

    Parameters
    ----------
    argv : sequence of str, optional
        The command line (without the program name); the command it names is loaded.
    load_all : bool
        Load every command's module (for tests and documentation).
    """
    parser = Parser(
        prog="windshear",
        description=(
            "Aerodynamics and lateral dynamics of airplanes in spatially sheared wind "
            "(a reproduction of D. D. Vicroy, J. Aircraft 1989)."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log diagnostics")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    selected = _selected(argv or ())
    modules = {c.module for c in COMMANDS if load_all or c.name == selected}
    for command in COMMANDS:
        if command.name in sub.choices:
            continue  # registered with an earlier command of the same module
        if command.module in modules:
            importlib.import_module(command.module).register(sub)
        else:
            # A stand-in that only lists the command; never run (its name selects the module).
            sub.add_parser(command.name, help=command.summary, add_help=False)
    return parser


def _subparser(parser: argparse.ArgumentParser, name: str | None):
    """The parser of sub-command ``name`` (None if there is none)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(name)
    return None


def _show_warning(message, category, filename, lineno, file=None, line=None):
    from tqdm import tqdm

    from studies.cli.jsonout import record_warning

    if issubclass(category, RuntimeWarning):  # numpy's floating-point warnings: a bug
        where = f"{os.path.basename(str(filename))}:{lineno}"
        message = (
            f"a floating-point problem in the computation ({message}, at {where}): a number "
            "may be inf or NaN; please report the command to the project"
        )
    # once per command (the same condition met by two studies is said once); through
    # tqdm: a progress bar on the terminal is cleared first and redrawn below
    if record_warning(category.__name__, str(message)):
        tqdm.write(f"windshear: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run the ``windshear`` command line; return the exit status.

    ``argv`` None (the ``windshear`` command, ``python -m studies``): the arguments of
    ``sys.argv``, and the process keeps the memory it frees for reuse
    (:mod:`studies.cli.allocator`); a list (a program or a test calling the command line):
    those arguments, and the process's allocator is left as it is.

    0 success; 2 an input or usage error (one line on stderr, ``windshear: error: ...``);
    130 interrupted (Ctrl-C: one line, clean-up done by the code that was interrupted).
    """
    try:
        if argv is None:  # the command's own process: it reuses what it frees
            from studies.cli.allocator import keep_freed_memory

            keep_freed_memory()
        return _main(sys.argv[1:] if argv is None else list(argv))
    except KeyboardInterrupt:
        print("windshear: interrupted", file=sys.stderr)
        return 130
    finally:
        _forget_unhandled_interrupt()  # the status is the one returned (campaign: 130 too)


def _forget_unhandled_interrupt() -> None:
    """Clear CPython's record of a KeyboardInterrupt that escaped generated code.

    CPython notes, process-wide, a KeyboardInterrupt that leaves code run by ``exec`` of a
    string (dataclasses, numba and namedtuple build code that way), even when it is caught
    further up, as here; under ``python -m`` the interpreter then kills itself with SIGINT
    at exit, so the status is -2, not 130 (one Ctrl-C in about 25 landed there). Each
    ``exec`` of a string starts by clearing that record.
    """
    exec("None")


def _unsigned_zeros(args) -> None:
    """``-0`` typed for a number is 0 (so the output says 'alpha 0 deg', not '-0'); the
    commands' own output formats coerce a result that rounds to zero the same way."""
    for name, value in vars(args).items():
        if isinstance(value, float):
            setattr(args, name, value + 0.0)  # -0.0 + 0.0 == +0.0, any other value kept
        elif isinstance(value, list) and value and all(isinstance(v, float) for v in value):
            setattr(args, name, [v + 0.0 for v in value])


def _main(argv: list[str]) -> int:
    parser = build_parser(argv)
    args, extra = parser.parse_known_args(argv)
    if extra:  # named by the sub-command's parser: its --help lists what it takes
        command = _subparser(parser, getattr(args, "command", None)) or parser
        command.error(f"unrecognized arguments: {' '.join(extra)}")
    _unsigned_zeros(args)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    from studies import interrupt
    from studies.cli.jsonout import collecting_warnings

    # a Ctrl-C is never lost in a callback (studies.interrupt)
    with warnings.catch_warnings(), collecting_warnings(), interrupt.installed():
        # Warnings are for the user of the command: printed as one line each, whatever
        # filters the calling process set (pytest turns them into errors), and listed in
        # the command's JSON output (studies.cli.jsonout).
        warnings.simplefilter("default")
        warnings.showwarning = _show_warning
        try:
            return int(args.func(args) or 0)
        except WindshearError as exc:
            print(f"windshear: error: {exc}", file=sys.stderr)
            return 2
        except BrokenPipeError:
            # The reader went away (e.g. `windshear lateral | head`): stop quietly, as the
            # Python documentation recommends, without a second error at interpreter exit.
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 1
        except OSError as exc:
            print(f"windshear: error: {exc}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    raise SystemExit(main())
