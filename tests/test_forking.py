"""Forks keep an interrupt (airfoil_tool.forking): a SIGINT that arrives while a fork runs its
Python hooks reaches the command-line handler in the code that forked, not inside a hook, where
the interrupt it raises would be dropped; in the parent and in the child."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

SCRIPT = r"""
import os, signal, subprocess, sys, time
from airfoil_tool import cli

signal.signal(signal.SIGINT, cli._on_signal)
os.register_at_fork(after_in_parent=lambda: time.sleep(1.5))   # a slow hook, as logging's can be
if sys.argv[1] == "deferred":
    from airfoil_tool.forking import defer_signals_in_forks
    defer_signals_in_forks()
subprocess.Popen(["sh", "-c", f"sleep 0.3; kill -INT {os.getpid()}"])   # no thread of ours sends it
try:
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    time.sleep(3.0)
    print("not interrupted")
except cli._Interrupted:
    print("interrupted where it forked")
"""


def run(mode: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", SCRIPT, mode], cwd=REPO, capture_output=True, text=True,
                          timeout=60, env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"})


@pytest.mark.slow
def test_robust_an_interrupt_during_a_forks_hooks_reaches_the_code_that_forked():
    deferred = run("deferred")
    assert deferred.stdout.strip() == "interrupted where it forked", deferred.stderr
    assert "Exception ignored" not in deferred.stderr
    # the second method: the same fork without the deferral loses the interrupt inside the hook
    bare = run("bare")
    assert bare.stdout.strip() == "not interrupted"
    assert "Exception ignored" in bare.stderr


CHILD = r"""
import os, signal, sys, time
from airfoil_tool import cli

signal.signal(signal.SIGTERM, cli._on_signal)
os.register_at_fork(after_in_child=lambda: time.sleep(1.5))    # a slow hook in the child
if sys.argv[1] == "deferred":
    from airfoil_tool.forking import defer_signals_in_forks
    defer_signals_in_forks()
pid = os.fork()
if pid == 0:
    try:
        time.sleep(3.0)
        print("child not interrupted", flush=True)
    except cli._Interrupted:
        print("child interrupted", flush=True)
    os._exit(0)
time.sleep(0.3)
os.kill(pid, signal.SIGTERM)          # while the child still runs its hooks
os.waitpid(pid, 0)
"""


@pytest.mark.slow
def test_robust_a_signal_to_a_child_during_its_fork_hooks_reaches_the_child():
    def child(mode):
        return subprocess.run([sys.executable, "-c", CHILD, mode], cwd=REPO, capture_output=True, text=True,
                              timeout=60, env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"})

    deferred = child("deferred")
    assert deferred.stdout.strip() == "child interrupted", deferred.stderr
    assert "Exception ignored" not in deferred.stderr
    bare = child("bare")                  # the second method: without the deferral it is lost in the hook
    assert bare.stdout.strip() == "child not interrupted" and "Exception ignored" in bare.stderr
