"""The CLI entry point itself: help, version, usage errors and the exit status of each outcome.

Exit statuses (``airfoil_tool.errors.EXIT_CODES``, the table of docs/cli.md): 0 ok, 1 a check
failed, 2 bad input, 3 environment, 70 a bug.
The two subprocess tests run the real console entry point; the rest call ``cli.main`` in-process.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import REPO, run_cli
from inproc import invoke

CHAIN = ["blend", "info", "plot", "polar", "polars", "score", "screen", "planform", "simulate", "design"]


def _commands_listed(help_text: str) -> list[str]:
    return [c for c in CHAIN if any(ln.split()[:1] == [c] for ln in help_text.splitlines())]


def test_e2e_help_lists_every_command_of_the_chain():
    r = run_cli("--help")
    assert r.returncode == 0 and r.stderr == ""
    assert _commands_listed(r.stdout) == CHAIN, r.stdout


@pytest.mark.slow
def test_e2e_unknown_command_is_one_line_exit_2():
    r = run_cli("no-such-command")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no-such-command" in lines[0] and "error" in lines[0], r.stderr


def test_golden_exit_codes_are_the_documented_table():
    from airfoil_tool.errors import EXIT_CODES

    def first_column(text: str) -> list[str]:
        lines = text.split("| Exit status | Meaning |")[1].strip().splitlines()[1:]
        rows = []
        for ln in lines:
            if not ln.startswith("|"):
                break
            rows.append(ln.split("|")[1].strip())
        return rows

    rows = first_column((REPO / "docs" / "cli.md").read_text())
    assert rows == ["0", "1", "2", "3", "70"]
    assert EXIT_CODES == {"ok": 0, "check_failed": 1, "input": 2, "environment": 3, "bug": 70}
    assert first_column((REPO / "README.md").read_text()) == rows


def test_invariant_cli_startup_imports_no_heavy_module():
    # `airfoil --help` stays fast: the command modules import numpy & co. only inside commands
    heavy = ("numpy", "scipy", "pandas", "matplotlib", "trimesh")
    code = ("import sys, airfoil_tool.cli; "
            f"print(','.join(m for m in {heavy!r} if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "", f"imported at CLI start-up: {r.stdout.strip()}"


def test_e2e_bare_command_prints_help_and_exits_0():
    r = invoke()
    assert r.returncode == 0
    assert _commands_listed(r.stdout) == CHAIN, r.stdout


def test_e2e_version_is_the_package_version():
    from airfoil_tool import __version__

    r = invoke("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"airfoil {__version__}"


def test_robust_missing_required_option_names_it_exit_2(tmp_path):
    r = invoke("blend", "s1223", "sd7037", "-o", tmp_path / "x.dat")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "--ratio" in lines[0], r.stderr
    assert not list(tmp_path.iterdir())


def test_robust_environment_problem_exits_3(monkeypatch):
    from airfoil_tool import geometry
    from airfoil_tool.errors import EnvironmentProblem

    def full_disk(_):
        raise EnvironmentProblem("no space left on device", path="cache")

    monkeypatch.setattr(geometry, "load_foil", full_disk)
    r = invoke("info", "naca4412")
    assert r.returncode == 3
    assert r.stderr.strip() == "airfoil: error: cache: no space left on device"


def test_robust_internal_error_is_one_line_exit_70_and_debug_shows_it(monkeypatch):
    from airfoil_tool import geometry

    def bug(_):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(geometry, "load_foil", bug)
    monkeypatch.delenv("AIRFOIL_DEBUG", raising=False)
    r = invoke("info", "naca4412")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 70 and len(lines) == 1, r.stderr
    assert "internal error" in lines[0] and "ZeroDivisionError" in lines[0] and "AIRFOIL_DEBUG" in lines[0]
    monkeypatch.setenv("AIRFOIL_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        invoke("info", "naca4412")


# ------------------------------------------------------------------ the console entry's exit

def _run_entry(prelude: str, *argv: str, entry: str = "run", timeout: float = 120):
    """Run ``airfoil_tool.cli.<entry>`` after ``prelude`` in a subprocess: ``run`` is the console
    script, ``main`` the same command with the interpreter's normal exit."""
    import os

    code = (f"import sys\n{prelude}\nfrom airfoil_tool.cli import {entry}\n"
            f"sys.argv = ['airfoil', *{list(argv)!r}]\n{entry}()\n")
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=REPO)


@pytest.mark.slow
def test_e2e_the_console_entry_skips_teardown_but_not_the_exit_work(tmp_path):
    mark = tmp_path / "thread.txt"
    prelude = (
        "import atexit, threading, time\n"
        "atexit.register(lambda: print('atexit handler ran', flush=False))\n"
        "def late():\n"
        "    time.sleep(0.3)\n"
        f"    open({str(mark)!r}, 'w').write('joined')\n"
        "threading.Thread(target=late).start()\n"
        "import logging\n"
        f"h = logging.FileHandler({str(tmp_path / 'log.txt')!r}, delay=False)\n"
        "logging.getLogger('t').addHandler(h); logging.getLogger('t').warning('logged before exit')\n"
        "import weakref\n"
        "class Box: pass\n"
        "keep = Box()\n"
        "weakref.finalize(keep, print, 'finalizer ran')\n")
    r = _run_entry(prelude, "--help")
    assert r.returncode == 0 and "Usage" in r.stdout
    assert "atexit handler ran" in r.stdout and "finalizer ran" in r.stdout        # atexit work, flushed
    assert mark.read_text() == "joined"                                              # the thread was joined
    assert (tmp_path / "log.txt").read_text().strip() == "logged before exit"


@pytest.mark.slow
@pytest.mark.parametrize("argv,status", [(("no-such-command",), 2), (("--version",), 0)])
def test_e2e_the_console_entry_exits_with_mains_status_and_its_whole_output(argv, status):
    r = _run_entry("", *argv)
    ref = _run_entry("", *argv, entry="main")          # the interpreter's normal exit
    assert r.returncode == status == ref.returncode
    assert (r.stdout, r.stderr) == (ref.stdout, ref.stderr)


def test_golden_the_exit_status_of_every_sys_exit_value(monkeypatch):
    from airfoil_tool import cli

    got = []
    monkeypatch.setattr("os._exit", lambda s: got.append(s))
    monkeypatch.setattr("atexit._run_exitfuncs", lambda: None)
    monkeypatch.setattr("threading._shutdown", lambda: None)      # not this test process's threads
    for code in (None, 0, 2, 130, "airfoil: stopped"):
        cli._exit_now(code)
    assert got == [0, 0, 2, 130, 1]                                # a message: printed, status 1


@pytest.mark.slow
def test_e2e_a_reader_that_stops_early_is_not_a_failed_check():
    import os

    env = dict(os.environ, PYTHONPATH=str(REPO))
    p = subprocess.Popen([sys.executable, "-m", "airfoil_tool", "score", "--re", "30000,60000,90000"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO, env=env)
    p.stdout.close()                     # the reader is gone before the first line (`... | head -0`)
    err = p.stderr.read()
    p.wait(timeout=120)
    assert p.returncode == 0 and err == b""
