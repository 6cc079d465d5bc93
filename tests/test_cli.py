"""The command line: one tree, built in one place, that answers at once."""

import argparse
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from cuebench.bench.design.cli import COMMAND_MODULES, build_parser, main
from cuebench.pilot.cli_options import Command


def test_every_command_module_registers():
    parser = build_parser()
    assert parser.prog == "cuebench"
    assert len(COMMAND_MODULES) == len(set(COMMAND_MODULES))


def test_unknown_command_is_one_line_exit_2(capsys):
    try:
        main(["no-such-command"])
    except SystemExit as exit_:
        assert exit_.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "invalid choice" in err


def test_console_script_runs():
    out = subprocess.run(
        [sys.executable, "-m", "cuebench.bench.design.cli", "--help"], capture_output=True,
        text=True,
        check=True,
    )
    assert "cuebench" in out.stdout


def _tree(parser) -> list[str]:
    """Every command of a parser, with its options and defaults, one line each (its
    arguments added as for a parse)."""
    lines = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                sub.format_help()  # adds a command's arguments, as parsing it does
                lines += [f"{name} {line}" for line in _tree(sub)]
        else:
            lines.append(f"{action.option_strings or action.dest} default={action.default!r} "
                         f"choices={action.choices!r} help={action.help!r}")
    handler = parser.get_default("handler")
    if handler is not None:
        lines.append(f"handler={handler.__module__}.{handler.__qualname__}")
    return lines


#: Builds the tree after importing the command modules in the order given on the command
#: line (names of the modules, the root's own last), and prints it.
_BUILD = """
import importlib, sys
modules = [importlib.import_module(name) for name in sys.argv[1:]]
from cuebench.bench.design import cli
from test_cli import _tree
print("\\n".join(_tree(cli.build_parser(modules))))
"""


def test_the_tree_is_the_same_whatever_the_order_of_imports_and_modules():
    """A fresh interpreter that imports the command modules in reverse order and builds
    the tree from them in that order builds this process's tree (built from them in
    their order, after the imports of the test collection's order)."""
    names = [module.__name__ for module in COMMAND_MODULES]
    out = subprocess.run([sys.executable, "-c", _BUILD, *names[::-1]], capture_output=True,
                         text=True, check=True, cwd=Path(__file__).parent)
    tree = out.stdout
    algorithm = "washout run ['--algorithm'] default='classical' choices=('classical', 'mpc')"
    assert algorithm in tree
    tune = "washout tune handler=cuebench.models.codesign.tuning_cli._tune"  # models layer
    assert tune in tree
    assert _tree(build_parser()) == tree.splitlines()


def test_a_command_declared_twice_or_outside_the_tree_is_refused():
    class Twice:
        COMMANDS = (Command(("washout", "omct"), "again", print),)

    class Stray:
        COMMANDS = (Command(("nowhere", "x"), "stray", print),)

    with pytest.raises(ValueError, match="command washout omct is declared twice"):
        build_parser((*COMMAND_MODULES, Twice))
    with pytest.raises(ValueError, match="command nowhere x has no place in the tree"):
        build_parser((*COMMAND_MODULES, Stray))


#: Libraries no ``--help`` may load: each takes from 0.1 s to seconds to import.
HEAVY = ("control", "scipy", "matplotlib", "mujoco", "numba", "rerun", "jsbsim", "dask",
         "rich", "numpy")


@pytest.mark.parametrize("argv", [["--help"], ["washout", "--help"], ["hexapod", "--help"]])
def test_help_loads_no_numerical_library(argv):
    code = ("import sys\nfrom cuebench.bench.design.cli import main\ntry:\n    main(sys.argv[1:])\n"
            "except SystemExit:\n    pass\n"
            "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    out = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True,
                         check=True)
    loaded = set(out.stdout.split())
    assert loaded.isdisjoint(HEAVY), loaded & set(HEAVY)


def test_cuebench_help_answers_within_a_second():
    """The console script's time, the best of three: its CPU time (user + system), which
    is its wall time on an idle core; the wall time of a loaded machine measures the
    other processes too."""
    script = Path(sys.executable).parent / "cuebench"
    times = []
    for _ in range(3):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([str(script), "--help"], capture_output=True, check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    assert min(times) < 1.0, times


def test_ctrl_c_in_a_command_gives_130_and_leaves_the_callers_handler(monkeypatch, capsys):
    """A command stopped by Ctrl-C exits 130 with one line; afterwards the caller's SIGINT
    handler is back (it ignored further ones only while the command reported), so the
    processes this one starts later still stop on Ctrl-C."""
    from types import SimpleNamespace

    import cuebench.bench.design.cli as design_cli

    def interrupted(args):
        raise KeyboardInterrupt("3 of 12 scenarios finished")

    parser = SimpleNamespace(parse_args=lambda argv: SimpleNamespace(handler=interrupted))
    monkeypatch.setattr(design_cli, "build_parser", lambda: parser)
    outer = signal.signal(signal.SIGINT, signal.default_int_handler)  # a terminal's
    try:
        assert design_cli.main(["faults"]) == 130
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, outer)
    assert capsys.readouterr().err.strip() == "cuebench: interrupted (3 of 12 scenarios finished)"
