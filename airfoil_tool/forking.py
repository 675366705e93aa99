"""Forks that keep an interrupt: a SIGINT or SIGTERM that arrives while a fork runs its hooks.

``os.fork`` (and so a ``multiprocessing`` worker, a process pool, a ``subprocess`` with a
``preexec_fn``) runs Python hooks around the fork: ``logging`` releases its lock in the parent,
``concurrent.futures`` its shutdown lock. An exception that a signal handler raises while such a
hook runs is printed and dropped (``Exception ignored in ...``), so the interrupt of the
command-line handler would be lost there, and the run would go on to its end.

:func:`defer_signals_in_forks` registers fork hooks of its own that open first and close last;
a handler asks :func:`deferred_by_fork` whether it runs inside them. If it does, the signal is
noted and the handler returns; :data:`RESEND_AFTER_S` after the fork the signal is sent again to
this process (from a short-lived thread: a signal unblocked or raised inside a hook would be
handled there again), and the handler then runs in the code that forked. The same holds in the
child: a signal sent to it while its hooks run (a parent that stops a process it has just
forked) reaches it once they are done.
"""

from __future__ import annotations

import os
import threading

#: the main thread is inside the fork hooks; the signal noted there
_STATE: dict = {"forking": False, "deferred": None}
_REGISTERED: list = []


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _before() -> None:
    if _main_thread():
        _STATE["forking"] = True


#: how long after the fork a deferred signal is sent again [s]: enough for the hook to return
RESEND_AFTER_S = 0.05


def _resend() -> None:
    got, _STATE["deferred"] = _STATE["deferred"], None
    if got is not None:
        os.kill(os.getpid(), got[1])


def _after_in_parent() -> None:
    if _main_thread():
        if _STATE["deferred"] is not None:       # (a signal while the timer starts is deferred too)
            threading.Timer(RESEND_AFTER_S, _resend).start()
        _STATE["forking"] = False


def _after_in_child() -> None:
    _STATE["forking"] = False
    got, _STATE["deferred"] = _STATE["deferred"], None
    if got is not None and got[0] == os.getpid():    # this child's own (one noted before the fork was the parent's)
        _STATE["deferred"] = got
        threading.Timer(RESEND_AFTER_S, _resend).start()


def defer_signals_in_forks() -> None:
    """Register the hooks (once per process; every later fork is covered). Code that forks calls
    it first. The modules known to register fork hooks are imported before, so theirs run inside."""
    if _REGISTERED or not hasattr(os, "register_at_fork"):
        return
    import concurrent.futures.thread  # noqa: F401  (registers fork hooks on import)
    import logging  # noqa: F401  (registers fork hooks on import)

    # "before" hooks run in the reverse order of registration and "after" hooks in that order:
    # registered last, these open first and close last
    os.register_at_fork(before=_before, after_in_parent=_after_in_parent, after_in_child=_after_in_child)
    _REGISTERED.append(True)


def deferred_by_fork(signum: int) -> bool:
    """For a signal handler: True when it runs inside the fork hooks of the main thread; the signal
    is then sent again once the fork is done, and the handler should return at once."""
    if _STATE["forking"]:
        _STATE["deferred"] = (os.getpid(), signum)
        return True
    return False
