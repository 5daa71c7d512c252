"""ride_opt.runtime.interrupts: an interrupt swallowed by a C extension is raised again, never lost."""

import os
import signal

import pytest

from ride_opt.runtime import interrupts


def _swallowed_ctrl_c():
    """Ctrl-C arriving inside code that clears the Python error (as CasADi's overload resolution does)."""
    try:
        os.kill(os.getpid(), signal.SIGINT)
        signal.sigtimedwait([], 0)  # let the handler run here (it runs at the next bytecode anyway)
    except KeyboardInterrupt:
        return True
    return False


def test_a_swallowed_interrupt_is_raised_again_by_check_once():
    with interrupts.latched():
        assert _swallowed_ctrl_c() and interrupts.pending() == signal.SIGINT
        with pytest.raises(KeyboardInterrupt):
            interrupts.check()
        assert interrupts.pending() is None
        interrupts.check()  # acted on: not raised twice
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_error_caused_by_a_swallowed_interrupt_becomes_the_interrupt():
    class Terminated(KeyboardInterrupt):
        pass

    with pytest.raises(Terminated) as info:
        with interrupts.latched({signal.SIGTERM: lambda s: Terminated(f"signal {s}")}):
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                signal.sigtimedwait([], 0)
            except Terminated:
                pass
            raise NotImplementedError("Wrong number or type of arguments")  # what the broken C call raised
    assert str(info.value) == f"signal {int(signal.SIGTERM)}"
    assert isinstance(info.value.__cause__, NotImplementedError)
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL and interrupts.pending() is None


def test_without_an_interrupt_nothing_changes():
    with pytest.raises(ValueError):
        with interrupts.latched():
            interrupts.check()
            raise ValueError("an ordinary error stays itself")
    assert interrupts.pending() is None


def test_ctrl_c_while_the_commands_load_ends_with_one_line_and_exit_130(monkeypatch, capsys):
    """The console script imports ``ride_opt.cli`` and calls ``main``; a Ctrl-C while ``main`` imports the
    commands (the numerical stack for some) ends with one line on stderr and exit code 130, no traceback."""
    import ast
    import inspect

    import ride_opt.cli as cli

    tree = ast.parse(inspect.getsource(cli))
    module_imports = {alias.name for node in tree.body if isinstance(node, ast.Import) for alias in node.names}
    module_imports |= {node.module for node in tree.body if isinstance(node, ast.ImportFrom)}
    # the rest (argparse, the commands, the numerical stack) loads inside main's guard
    assert module_imports <= {"os", "sys", "__future__", "collections.abc", "typing"}

    def interrupted_import():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted_import)
    assert cli.main(["--help"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["ride-opt: interrupted"]
