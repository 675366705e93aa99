"""End to end: the CLI entry point itself (help, version, usage errors)."""

from conftest import run_cli


def test_help_lists_the_design_chain():
    r = run_cli("--help")
    assert r.returncode == 0
    assert "Usage" in r.stdout


def test_unknown_command_is_one_line_exit_2():
    r = run_cli("no-such-command")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
