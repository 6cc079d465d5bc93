"""The ``cuebench`` command line: the one command tree, and its ``cuebench design`` command.

Every command is a :class:`pilot.cli_options.Command` declared in the ``COMMANDS`` of
its group's module, in the lowest layer that can serve it; this module, the
application's root, lists those modules (:data:`COMMAND_MODULES`) and builds the tree
from them in one place (:func:`build_parser`): the groups in :data:`ORDER`, each
group's commands by name, whatever the order of the modules or of their imports. A
command's arguments are added when it is parsed or its help is shown, and its
handler imports its libraries when it runs, so ``cuebench --help`` loads no numerical
library. A handler takes the parsed arguments and returns the exit status. Bad input
(:class:`pilot.InputError`) is printed as one line and gives exit status 2; Ctrl-C
(KeyboardInterrupt) in any command is one line and exit status 130. ``cuebench
design`` (the integrated design of Fig. 1 in one command) is declared here.
"""

from __future__ import annotations

import argparse
import atexit
import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from types import ModuleType

from cuebench.bench import faults_cli, loads_cli, verify_cli
from cuebench.models import cli as models_cli
from cuebench.models.codesign import cueing_cli, tuning_cli
from cuebench.pilot import aircraft_cli, flights_cli
from cuebench.pilot import cli as pilot_cli
from cuebench.pilot.cli_options import Command, output_option
from cuebench.washout import cli as washout_cli
from cuebench.washout import envelope_cli

__all__ = ["COMMANDS", "COMMAND_MODULES", "GROUPS", "ORDER", "build_parser", "every_command",
           "main", "run"]

#: The modules whose ``COMMANDS`` make the tree (this module adds ``design``).
COMMAND_MODULES: tuple[ModuleType, ...] = (
    pilot_cli, aircraft_cli, flights_cli, washout_cli, envelope_cli, models_cli, tuning_cli,
    cueing_cli, verify_cli, faults_cli, loads_cli)

#: The command groups and their help.
GROUPS = {
    "pilot": "pilot–aircraft analysis (paper step 1)",
    "aircraft": "aircraft files from JSBSim",
    "flights": "flight files (JSBSim flown by the pilot model)",
    "washout": "classical washout and MPC cueing (paper step 2)",
    "hexapod": "hexapod kinematics, workspace objective and geometry optimisation",
}

#: The groups and top-level commands in the order of the paper's process (Fig. 1).
ORDER = ("pilot", "aircraft", "flights", "washout", "envelope", "hexapod", "verify", "inspect",
         "faults", "loads", "design")


_NUMBER = r"(\d+\.?\d*(e[-+]?\d+)?|\.\d+(e[-+]?\d+)?|inf(inity)?|nan)"
#: What argparse reads as a value, not as an option, after an option: a number, or a
#: comma-separated list of numbers, that starts with a minus sign (``--weights -1,0,0``).
#: argparse's own pattern knows single plain numbers only, so ``-1,0,0`` or ``-1e-3``
#: would be taken for an unknown option ("expected one argument").
NEGATIVE_NUMBERS = re.compile(rf"^-{_NUMBER}(,\s*[-+]?{_NUMBER})*$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, exit status 2, that reads a
    negative number or number list after an option as its value (:data:`NEGATIVE_NUMBERS`),
    and that adds its arguments (``arguments(parser)``) when first parsed or shown."""

    def __init__(self, *args,
                 arguments: Callable[[argparse.ArgumentParser], None] | None = None,
                 **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBERS
        self._arguments = arguments

    def _configure(self) -> None:
        if self._arguments is not None:
            arguments, self._arguments = self._arguments, None
            arguments(self)

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        self._configure()
        return super().parse_known_args(args, namespace)

    def format_help(self) -> str:
        self._configure()
        return super().format_help()

    def format_usage(self) -> str:
        self._configure()
        return super().format_usage()

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def every_command(modules: Iterable[ModuleType] = COMMAND_MODULES) -> list[Command]:
    """The commands of ``modules`` and of this module, checked: one command per path, each
    top-level name in :data:`ORDER`, each group in :data:`GROUPS`."""
    commands = [*(command for module in modules for command in module.COMMANDS), *COMMANDS]
    seen: set[tuple[str, ...]] = set()
    for command in commands:
        name = " ".join(command.path)
        if command.path in seen:
            raise ValueError(f"command {name} is declared twice")
        if command.path[0] not in ORDER or (len(command.path) == 2) != (
                command.path[0] in GROUPS):
            raise ValueError(f"command {name} has no place in the tree (ORDER, GROUPS)")
        seen.add(command.path)
    return commands


def _add(subparsers: argparse._SubParsersAction, name: str, command: Command) -> None:
    parser = subparsers.add_parser(name, help=command.help,
                                   description=command.description or command.help,
                                   arguments=command.arguments)
    parser.set_defaults(handler=command.handler)


def build_parser(modules: Sequence[ModuleType] = COMMAND_MODULES) -> argparse.ArgumentParser:
    """The ``cuebench`` parser: every command of ``modules`` (and ``design``) in one tree."""
    commands = every_command(modules)
    parser = _Parser(
        prog="cuebench",
        description="Integrated design and verification of flight-simulator motion cueing.",
    )
    top = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in ORDER:
        if name not in GROUPS:
            for command in commands:
                if command.path == (name,):
                    _add(top, name, command)
            continue
        group = top.add_parser(name, help=GROUPS[name], description=GROUPS[name])
        members = group.add_subparsers(dest=f"{name}_command", required=True, metavar="COMMAND")
        for command in sorted((c for c in commands if c.path[0] == name),
                              key=lambda c: c.path[1]):
            _add(members, command.path[1], command)
    return parser


def _design_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config", type=Path, default=None,
        help="design configuration (TOML or JSON; default: the shipped Wright Flyer design)",
    )
    parser.add_argument("-o", "--out", type=output_option("directory"), default="out/design",
                        help="output directory (default: out/design)")
    parser.add_argument("--no-cache", action="store_true", help="recompute every stage")
    parser.add_argument(
        "--quick", action="store_true",
        help="smoke test: two short flights, tiny optimiser budget, one fault scenario",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def _design(args: argparse.Namespace) -> int:
    from cuebench.bench.design.config import load_design_config, quick_config
    from cuebench.bench.design.pipeline import run_design
    from cuebench.bench.design.report import markdown_summary
    from cuebench.bench.design.verdict import describe

    config = load_design_config(args.config)
    if args.quick:
        config = quick_config(config)
    results = run_design(
        config, args.out, use_cache=not args.no_cache, progress=not args.quiet
    )
    print(markdown_summary(results), end="")
    for warning in _warnings(results.to_json()):
        print(f"cuebench: warning: {warning}", file=sys.stderr)
    failed = [stage for stage in results.stages if stage.status == "failed"]
    for stage in failed:
        print(f"cuebench: error: stage {stage.name}: {stage.detail}", file=sys.stderr)
    if any(stage.input_error for stage in failed):
        return 2
    verdict = results.verdict
    for check in verdict.checks:
        if not check.passed:
            print(f"cuebench: design fails {describe(check)}", file=sys.stderr)
    return 0 if verdict.passed else 1


def _warnings(results: object) -> list[str]:
    """Every entry of a ``warnings`` list anywhere in the results' JSON, in order, once each."""
    found: list[str] = []
    if isinstance(results, dict):
        for key, value in results.items():
            found += [str(w) for w in value] if key == "warnings" else _warnings(value)
    elif isinstance(results, list):
        for value in results:
            found += _warnings(value)
    return list(dict.fromkeys(found))


#: The command of this module: the whole design.
COMMANDS = (
    Command(("design",), "run the whole integrated design (Fig. 1) and write the report",
            _design, _design_arguments, description=(
                "Run pilot adaptation, washout tuning, flight files, simulator trajectories, "
                "the envelope, hexapod optimisation, MuJoCo verification and the fault "
                "campaign, then the feedback step; write OUT/index.html, OUT/results.json and "
                "print a Markdown summary. Stages are cached in OUT/.cache by the hash of "
                "their inputs.")),
)


def _close_progress() -> None:
    """Close the progress bars a command left open (none when it never loaded them)."""
    progress = sys.modules.get("cuebench.pilot.progress")
    if progress is not None:
        progress.close_all()


def _is_input_error(err: Exception) -> bool:
    """Whether ``err`` is bad input (:class:`pilot.validation.InputError`). Only a command
    that loaded :mod:`pilot.validation` can raise one, so ``--help`` need not load it (nor
    numpy with it)."""
    validation = sys.modules.get("cuebench.pilot.validation")
    return validation is not None and isinstance(err, validation.InputError)


def main(argv: list[str] | None = None) -> int:
    """Run one command; return its exit status.

    Ctrl-C is ignored from the moment it stops a command until :func:`main` returns (a
    second one must not cut the report short); then the caller's handler is back, so a
    program that calls :func:`main` (or a test) keeps its own, and the processes it starts
    later are not born deaf to Ctrl-C.
    """
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if in_main else None
    try:
        args = build_parser().parse_args(argv)
        from cuebench.pilot.blas_threads import single_threaded_blas

        single_threaded_blas()  # before the command loads scipy or starts its workers
        return int(args.handler(args) or 0)
    except Exception as err:
        if not _is_input_error(err):
            raise
        _close_progress()
        print(f"cuebench: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:
        # The command is over: a further Ctrl-C while it exits must not raise again.
        if in_main:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        _close_progress()
        detail = f" ({err})" if str(err) else ""
        print(f"cuebench: interrupted{detail}", file=sys.stderr)
        return 130
    finally:
        _close_progress()
        if in_main and previous is not None:
            signal.signal(signal.SIGINT, previous)


def run() -> None:
    """The ``cuebench`` program: :func:`main`, then exit with its status.

    After Ctrl-C it exits at once, without finalising the interpreter (which takes
    seconds with MuJoCo, rerun and Dask loaded): every result is written by then, each
    file complete or absent (:mod:`pilot.atomic_write`).
    """
    status = main()
    if status == 130:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # exiting: a further Ctrl-C is moot
        atexit._run_exitfuncs()  # the exit handlers (multiprocessing's clean-up), not the rest
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":
    run()
