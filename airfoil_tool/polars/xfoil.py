"""XFOIL backend: run Debian's ``xfoil`` (6.99) as a subprocess and return :class:`Polar` objects.

How one polar is computed (facts a-e, measured on Debian xfoil 6.99):

* a. The Debian build aborts at the first OPER solve without an X display while graphics
  are on, and dies with SIGFPE with graphics off (it traps floating-point exceptions). So
  XFOIL keeps its graphics on and runs against a virtual X server: :class:`XServer` starts
  one ``Xvfb -displayfd N -nolisten tcp`` per batch (the server picks a free display number)
  and every XFOIL child gets ``DISPLAY`` pointing at it. When ``Xvfb`` itself is absent but
  ``xvfb-run`` is present, each XFOIL is wrapped in ``xvfb-run -a`` instead (slower).
* b. The polar file has no Cp,min: ``CPMN`` is issued after every ``ALFA`` and the
  "Minimum Viscous Cp" line is parsed; that is XFLR5's Cpmin column.
* c. ``ASEQ`` silently stops after 4 non-converged points, so every point is its own
  ``ALFA``. The sweep runs from the alpha nearest 0 up to the maximum, then ``INIT`` and
  from that alpha down to the minimum (at low Re the answer depends on sweep direction).
  A point whose output holds ``VISCAL:  Convergence failed`` is non-converged: it is left
  out of the polar and counted in :attr:`Polar.n_failed`.
* d. ``LOAD`` fails for paths over 64 characters and SAVE/PACC prompts swallow commands
  when files exist; two XFOILs in one folder break each other. So every run gets a fresh
  temporary directory with short file names (``f.dat``, ``p.txt``), stdin is closed after
  the script, the process group is killed after ``timeout_s``, and a missing or empty result
  is a failure (:class:`PolarRun` with ``error`` set; a batch carries on with the others).
* e. One 33-point polar takes 0.6-5 s: :func:`run_xfoil_batch` runs one XFOIL per worker.
* f. Nothing outlives a run. Every child (Xvfb, each XFOIL) is tracked by the batch's
  :class:`XServer`; an interrupt (SIGINT, or SIGTERM, which the batch turns into the same
  ``KeyboardInterrupt`` while it runs) kills every running XFOIL at once, removes its
  temporary folder and stops Xvfb before the interrupt goes on (the CLI then prints
  ``airfoil: interrupted`` and exits 130). Xvfb and XFOIL are started with
  ``PR_SET_PDEATHSIG`` (Linux), so a parent killed with SIGKILL takes them along. Every temporary
  folder holds a marker with the pid of its process; a folder whose process is gone and that is
  older than :data:`STALE_AFTER_S` is removed by the next run (:func:`clean_stale_run_dirs`).

Units: ``re`` is the chord Reynolds number (-), ``alphas_deg`` in degrees, ``timeout_s`` in
seconds. Coefficients are XFOIL's (chord-normalised).
"""

from __future__ import annotations

import contextlib
import os
import re as _re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from airfoil_tool.errors import EnvironmentProblem, InputError
from airfoil_tool.polars.identity import analysis_coordinates, check_reynolds, coordinate_lines

INSTALL_HINT = "sudo apt-get install xfoil xvfb xauth"
DEFAULT_TIMEOUT_S = 300.0
#: A point that does not finish within this many seconds is a hung XFOIL (killed, skipped).
DEFAULT_POINT_TIMEOUT_S = 5.0
#: In the second pass, after this many consecutive non-converged points a fresh XFOIL goes on.
RESTART_AFTER_FAILURES = 2
#: A second pass (with fresh restarts) is run when the first lost more than this fraction.
AUTO_FRESH_FRACTION = 0.1
#: XFOIL 6.99 array limit on airfoil nodes (IQX in XFOIL.INC, Debian build).
MAX_RAW_NODES = 360

#: name prefix of the temporary folder of one XFOIL run (in :func:`tempfile.gettempdir`)
RUN_DIR_PREFIX = "afx"
# the owner marker of a run folder and the age after which a later run removes a stale one
from airfoil_tool.fileio import OWNER_MARKER, STALE_AFTER_S  # noqa: E402,F401

_CONV_FAIL = "VISCAL:  Convergence failed"
_CPMIN_INV = _re.compile(r"Minimum Inviscid Cp\s*=\s*(\S+)")
_CPMIN_VIS = _re.compile(r"Minimum Viscous\s+Cp\s*=\s*(\S+)")
_VERSION = _re.compile(r"XFOIL\s+Version\s+([0-9.]+)")


# --------------------------------------------------------------------------- processes


class RunCancelled(Exception):
    """The batch was interrupted: no further XFOIL is started."""


def _death_signal_setter(sig: int):
    """A ``preexec_fn`` that makes the child receive ``sig`` when its parent dies (Linux
    ``prctl(PR_SET_PDEATHSIG)``), or None where that does not exist.

    The ctypes function is looked up here, in the parent; the child only calls it (no import,
    no lock), so it is safe to use from a threaded parent. If the parent died before the call,
    the child sends itself ``sig``. A ``preexec_fn`` makes the fork run Python's fork hooks, so an
    interrupt arriving in them is deferred (:mod:`airfoil_tool.forking`)."""
    if not sys.platform.startswith("linux"):
        return None
    from airfoil_tool.forking import defer_signals_in_forks

    defer_signals_in_forks()
    try:
        import ctypes

        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # pragma: no cover
        return None
    parent = os.getpid()

    def preexec() -> None:
        prctl(1, int(sig), 0, 0, 0)     # 1 = PR_SET_PDEATHSIG
        if os.getppid() != parent:
            os.kill(os.getpid(), int(sig))

    return preexec


def _alive(pid: int) -> bool:
    from airfoil_tool.fileio import pid_alive

    return pid_alive(pid)


def _make_run_dir() -> Path:
    """A fresh temporary folder for one XFOIL run, marked with this process's pid."""
    from airfoil_tool.fileio import make_owned_dir

    return make_owned_dir(RUN_DIR_PREFIX)


def clean_stale_run_dirs(root: str | os.PathLike | None = None, *,
                         stale_after_s: float = STALE_AFTER_S) -> list[Path]:
    """Remove the XFOIL run folders ``<root>/afx*`` (``root``: the system temporary folder) left by
    processes that are gone (:func:`airfoil_tool.fileio.clean_stale_owned_dirs`)."""
    from airfoil_tool.fileio import clean_stale_owned_dirs

    base = Path(root) if root is not None else Path(tempfile.gettempdir())
    return clean_stale_owned_dirs(base, RUN_DIR_PREFIX, stale_after_s=stale_after_s)


@contextlib.contextmanager
def _terminate_as_interrupt():
    """While the block runs, SIGTERM raises ``KeyboardInterrupt`` in the main thread (as SIGINT
    does), so a terminated batch cleans up like an interrupted one. Only when called from the
    main thread and SIGTERM still has its default action (a handler set by the program stays)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        old = signal.getsignal(signal.SIGTERM)
    except (ValueError, AttributeError):  # pragma: no cover
        yield
        return
    if old is not signal.SIG_DFL:
        yield
        return

    def on_term(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_IGN)    # once: the cleanup must not be cut
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def _shielded():
    """Ignore SIGINT and SIGTERM in the block (the cleanup after an interrupt); main thread only."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for sig in old:
        signal.signal(sig, signal.SIG_IGN)
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h if h is not None else signal.SIG_DFL)


# --------------------------------------------------------------------------- programs


def find_xfoil() -> str:
    """Path of the ``xfoil`` program, or a one-line :class:`EnvironmentProblem` saying how to install it."""
    exe = shutil.which("xfoil")
    if exe is None:
        raise EnvironmentProblem(f"xfoil is not installed (on Debian/Ubuntu: {INSTALL_HINT})")
    return exe


_VERSIONS: dict[str, str] = {}


def xfoil_version() -> str:
    """The version of the installed ``xfoil`` (``"6.99"``), read from its start-up banner.

    XFOIL prints the banner before it needs a display, so ``QUIT`` on stdin is enough; the answer
    is kept per program path for the life of the process. ``"unknown"`` when no banner is found.
    """
    exe = find_xfoil()
    hit = _VERSIONS.get(exe)
    if hit is not None:
        return hit
    try:
        r = subprocess.run([exe], input=b"QUIT\n", capture_output=True, timeout=20,
                           start_new_session=True, cwd=tempfile.gettempdir())
        m = _VERSION.search(r.stdout.decode(errors="replace"))
        v = m.group(1) if m else "unknown"
    except (OSError, subprocess.TimeoutExpired):
        v = "unknown"
    _VERSIONS[exe] = v
    return v


def find_xvfb() -> tuple[str, str]:
    """``("Xvfb", path)`` or ``("xvfb-run", path)``; EnvironmentProblem with the install line if neither."""
    exe = shutil.which("Xvfb")
    if exe:
        return "Xvfb", exe
    exe = shutil.which("xvfb-run")
    if exe and shutil.which("xauth"):
        return "xvfb-run", exe
    raise EnvironmentProblem("XFOIL needs a virtual X server but Xvfb is not installed "
                      f"(on Debian/Ubuntu: {INSTALL_HINT})")


class XServer:
    """One virtual X server for a batch of XFOIL runs, and the batch's process registry
    (context manager).

    ``Xvfb -displayfd`` chooses a free display number itself and writes it to a pipe; the
    server is started so that it receives SIGTERM when this process dies (fact f) and is
    killed on exit. With only ``xvfb-run`` available, :attr:`wrapper` is the ``xvfb-run -a``
    prefix put in front of every XFOIL command and no server is started.

    Every XFOIL of the batch is registered (:meth:`track`); :meth:`cancel` kills them all at
    once and makes :meth:`check` raise :class:`RunCancelled`, so no further one starts.
    """

    def __init__(self, mode: str | None = None):
        self.kind, self.exe = find_xvfb() if mode is None else (mode, shutil.which(mode) or mode)
        self.display: str | None = None
        self.wrapper: list[str] = []
        self._proc: subprocess.Popen | None = None
        self._lock = threading.Lock()
        self._children: set[subprocess.Popen] = set()
        self.cancelled = threading.Event()

    def track(self, proc: subprocess.Popen) -> None:
        """Register a running XFOIL; killed at once if the batch is cancelled already."""
        with self._lock:
            self._children.add(proc)
        if self.cancelled.is_set():
            _kill_group(proc)

    def untrack(self, proc: subprocess.Popen) -> None:
        with self._lock:
            self._children.discard(proc)

    def check(self) -> None:
        """Raise :class:`RunCancelled` once the batch is cancelled."""
        if self.cancelled.is_set():
            raise RunCancelled("the polar batch was interrupted")

    def cancel(self) -> None:
        """Stop the batch: no new XFOIL starts, every running one is killed (process group)."""
        self.cancelled.set()
        with self._lock:
            procs = list(self._children)
        for p in procs:
            _kill_group(p)

    def __enter__(self) -> "XServer":
        clean_stale_run_dirs()
        if self.kind == "xvfb-run":
            self.wrapper = [self.exe, "-a"]
            return self
        try:
            return self._start()
        except BaseException:
            self.close()
            raise

    def _start(self) -> "XServer":
        r, w = os.pipe()
        try:
            self._proc = subprocess.Popen(
                [self.exe, "-displayfd", str(w), "-nolisten", "tcp", "-screen", "0", "800x600x24"],
                pass_fds=(w,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True,
                preexec_fn=_death_signal_setter(signal.SIGTERM))
            os.close(w)
            w = -1
            buf = b""
            deadline = time.monotonic() + 15.0
            while not buf.endswith(b"\n"):
                left = deadline - time.monotonic()
                if left <= 0 or not select.select([r], [], [], left)[0]:
                    break
                chunk = os.read(r, 64)
                if not chunk:
                    break
                buf += chunk
        finally:
            if w >= 0:
                os.close(w)
            os.close(r)
        num = buf.strip().decode(errors="replace")
        if not num.isdigit():
            self.close()
            raise EnvironmentProblem(f"could not start Xvfb for XFOIL (is it installed? {INSTALL_HINT})")
        self.display = f":{num}"
        return self

    def env(self) -> dict[str, str]:
        e = dict(os.environ)
        if self.display:
            e["DISPLAY"] = self.display
        return e

    def close(self) -> None:
        p, self._proc = self._proc, None
        if p is not None and p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:  # pragma: no cover
                pass
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:  # pragma: no cover
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()

    def __exit__(self, *exc) -> None:
        if exc and exc[0] is not None:
            self.cancel()
        self.close()


# --------------------------------------------------------------------------- one run


@dataclass
class PolarRun:
    """Outcome of one XFOIL polar run.

    ``polar`` is None when the run failed as a whole (``error`` then says why: timeout, crash,
    no result file). ``n_attempted`` counts the distinct requested alphas, ``elapsed_s`` the
    wall time of the XFOIL process in seconds; ``log`` is XFOIL's console output.
    """

    foil: str
    re: float
    polar: object | None
    n_attempted: int
    elapsed_s: float
    error: str | None = None
    log: str = field(default="", repr=False)
    tag: object = None
    info: dict = field(default_factory=dict)   # backend extras (e.g. NeuralFoil confidence)

    @property
    def n_converged(self) -> int:
        return 0 if self.polar is None else len(self.polar.data)


def sweep_order(alphas_deg: Sequence[float]) -> tuple[list[float], list[float]]:
    """Split the requested alphas into the two sweeps of fact c.

    Returns ``(up, down)``: ``up`` starts at the alpha nearest 0 and rises to the maximum;
    ``down`` starts again at that alpha (after ``INIT``) and falls to the minimum. ``down`` is
    empty when no alpha lies below the pivot.
    """
    a = sorted({round(float(x), 6) for x in alphas_deg})
    if not a:
        raise InputError("no angle of attack given", field="alphas_deg")
    pivot = min(a, key=lambda x: (abs(x), -x))
    up = [x for x in a if x >= pivot]
    below = [x for x in a if x < pivot]
    down = [pivot] + sorted(below, reverse=True) if below else []
    return up, down


def _fmt(x: float) -> str:
    return f"{x:.6g}"


INIT = "INIT"


def sweep_plan(alphas_deg: Sequence[float]) -> list:
    """The command plan of fact c: alphas (floats) up from the pivot, ``INIT``, alphas down."""
    up, down = sweep_order(alphas_deg)
    return list(up) + ([INIT] + list(down) if down else [])


def build_script(name_file: str, polar_file: str, re: float, plan: Sequence, ncrit: float,
                 mach: float, panels: int | None, iterations: int,
                 xtr: tuple[float, float] = (1.0, 1.0)) -> str:
    """The XFOIL command script of one run (graphics stay on; see fact a).

    ``plan`` items are alphas in degrees (each becomes ``ALFA a`` + ``CPMN``) or :data:`INIT`
    (re-initialise the boundary layers before the next point). ``INIT`` toggles XFOIL's
    "boundary layers initialised" flag: after a solved point it makes the next one start cold,
    but in a fresh XFOIL (flag still off) it makes XFOIL assume boundary layers that do not
    exist (``BLs are assumed to be initialized``; SIGFPE at the next ``ALFA``). So ``INIT``
    items before the first alpha are left out: the first point of a fresh XFOIL starts cold
    anyway. ``xtr``: forced transition x/c (top, bottom); anything but (1, 1) adds
    ``XTR top bot`` to the ``VPAR`` menu.
    """
    plan = list(plan)
    while plan and isinstance(plan[0], str):
        plan.pop(0)
    lines = [f"LOAD {name_file}"]
    if panels is not None:
        lines += ["PPAR", f"N {int(panels)}", "", "", "PANE"]
    trip = [] if tuple(xtr) == (1.0, 1.0) else [f"XTR {_fmt(xtr[0])} {_fmt(xtr[1])}"]
    lines += ["OPER", f"VISC {_fmt(re)}", f"MACH {_fmt(mach)}", "VPAR", f"N {_fmt(ncrit)}",
              *trip, "", f"ITER {int(iterations)}", "PACC", polar_file, ""]
    for item in plan:
        if isinstance(item, str):
            lines.append(item)
        else:
            lines += [f"ALFA {_fmt(item)}", "CPMN"]
    lines += ["PACC", "", "QUIT", ""]
    return "\n".join(lines)


def _split_points(log: str, n_cmds: int) -> list[tuple[bool, float]]:
    """Per ALFA command: (converged, viscous Cp,min) from XFOIL's console output.

    Each ``CPMN`` prints one "Minimum Inviscid Cp" line (and, once a viscous solution exists,
    one "Minimum Viscous Cp" line); the text between two such reports belongs to one ALFA.
    Commands with no report (crash, desync, truncated output) count as non-converged.
    """
    out: list[tuple[bool, float]] = []
    pos = 0
    for m in _CPMIN_INV.finditer(log):
        chunk = log[pos:m.start()]
        tail_end = log.find("\n", m.end())
        tail_end = len(log) if tail_end < 0 else tail_end
        nxt = log.find("\n", tail_end + 1)
        nxt = len(log) if nxt < 0 else nxt
        mv = _CPMIN_VIS.search(log, tail_end, nxt + 1)
        cp = float("nan")
        if mv:
            try:
                cp = float(mv.group(1))
            except ValueError:
                pass
        out.append((_CONV_FAIL not in chunk, cp))
        pos = (mv.end() if mv else m.end())
        if len(out) == n_cmds:
            break
    out += [(False, float("nan"))] * (n_cmds - len(out))
    return out


def parse_pacc(text: str) -> np.ndarray:
    """Rows of an XFOIL 6.99 PACC save file as an (n, >=7) array (alpha CL CD CDp CM Xtr_t Xtr_b ...)."""
    rows = []
    started = False
    for line in text.splitlines():
        if not started:
            started = line.strip().startswith("------")
            continue
        parts = line.split()
        if len(parts) < 7:
            continue
        try:
            rows.append([float(p) for p in parts[:7]])
        except ValueError:
            continue
    return np.array(rows, dtype=float).reshape(-1, 7)


def _xfoil_version(log: str) -> str:
    m = _VERSION.search(log)
    return f"xfoil {m.group(1)}" if m else "xfoil"


def _write_dat(path: Path, name: str, xy: np.ndarray) -> None:
    # XFOIL reads a labeled (Selig) file; the name must not look like numbers. The lines are
    # those the geometry hash of the polar's identity is taken of.
    label = name if not _re.match(r"^\s*[-+.\d]", name) else "foil " + name
    body = "\n".join(coordinate_lines(xy))
    path.write_text(f"{label}\n{body}\n")


def make_polar(name: str, re: float, rows: np.ndarray, cpmin: Sequence[float], *, mach: float,
               ncrit: float, panels: int | None, source: str, n_failed: int,
               xtr: tuple[float, float] = (1.0, 1.0)):
    """Build a :class:`~airfoil_tool.polars.model.Polar` (type 1) from parsed XFOIL rows."""
    from airfoil_tool.polars.model import Polar

    df = {"alpha_deg": rows[:, 0], "cl": rows[:, 1], "cd": rows[:, 2], "cdp": rows[:, 3],
          "cm": rows[:, 4], "xtr_top": rows[:, 5], "xtr_bot": rows[:, 6],
          "cpmin": np.asarray(cpmin, dtype=float)}     # sorted by alpha (stable) by Polar
    return Polar(foil=name, re=float(re), data=df, mach=float(mach), ncrit=float(ncrit),
                 polar_type=1, source=source, panels=panels, n_failed=int(n_failed),
                 xtr_forced=(float(xtr[0]), float(xtr[1])))


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


@dataclass
class _Segment:
    log: str
    rows: np.ndarray
    flags: list[tuple[bool, float]]   # one per command that produced a CPMN report
    error: str | None                 # crash / hang / timeout text, None if XFOIL quit normally
    timed_out: bool                   # the polar's whole time budget ran out
    hung: bool                        # no point finished within point_timeout_s
    elapsed_s: float
    fresh_start: bool = False         # stopped on purpose after a run of failed points


_MARK = b"Minimum Inviscid Cp"
_CONV_FAIL_B = _CONV_FAIL.encode()


def _run_segment(exe: str, xserver: XServer, name: str, xy: np.ndarray, re: float,
                 plan: Sequence, ncrit: float, mach: float, panels: int | None,
                 iterations: int, timeout_s: float, point_timeout_s: float,
                 restart_after: int = 0, xtr: tuple[float, float] = (1.0, 1.0)) -> _Segment:
    """One XFOIL process in a fresh temporary directory (fact d).

    XFOIL's console output is made unbuffered (``GFORTRAN_UNBUFFERED_PRECONNECTED``) and read
    as it comes: every ``CPMN`` report marks one finished point. When no point finishes within
    ``point_timeout_s`` (XFOIL can loop forever on a diverged solution) or the segment's time
    budget ``timeout_s`` is spent, the process group is killed. With ``restart_after`` = k > 0
    the process is also stopped after k consecutive non-converged points (``fresh_start``):
    their garbage boundary layers would spoil the rest of the sweep.
    """
    script = build_script("f.dat", "p.txt", re, plan, ncrit, mach, panels, iterations, xtr)
    xserver.check()
    tmp = _make_run_dir()
    t0 = time.monotonic()
    err, timed_out, hung, fresh = None, False, False, False
    n_cmds = sum(1 for item in plan if not isinstance(item, str))
    chunks: list[bytes] = []
    n_marks = 0
    try:
        _write_dat(tmp / "f.dat", name, xy)
        env = xserver.env()
        env["GFORTRAN_UNBUFFERED_PRECONNECTED"] = "y"
        proc = subprocess.Popen(xserver.wrapper + [exe], cwd=tmp, stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                env=env, start_new_session=True,
                                preexec_fn=_death_signal_setter(signal.SIGKILL))
        xserver.track(proc)
        try:
            try:
                proc.stdin.write(script.encode())
                proc.stdin.close()   # EOF after the script
            except BrokenPipeError:
                pass
            fd = proc.stdout.fileno()
            deadline = t0 + max(timeout_s, 0.001)
            last_progress = t0
            n_marks, pending, consec = 0, b"", 0
            while not fresh:
                now = time.monotonic()
                wait = min(deadline - now, last_progress + point_timeout_s - now)
                if wait <= 0:
                    if now >= deadline:
                        err, timed_out = "timed out", True
                    else:
                        err, hung = f"no progress for {point_timeout_s:g} s (xfoil hung)", True
                    _kill_group(proc)
                    break
                if not select.select([fd], [], [], wait)[0]:
                    continue
                data = os.read(fd, 1 << 16)
                if not data:
                    break
                chunks.append(data)
                pending += data
                while True:
                    i = pending.find(_MARK)
                    if i < 0:
                        break
                    point_text, pending = pending[:i], pending[i + len(_MARK):]
                    n_marks += 1
                    last_progress = time.monotonic()
                    consec = consec + 1 if _CONV_FAIL_B in point_text else 0
                    if restart_after and consec >= restart_after and n_marks < n_cmds:
                        fresh = True
                        _kill_group(proc)
                        break
        except BaseException:       # interrupted: the child goes at once
            _kill_group(proc)
            raise
        finally:
            if proc.poll() is None:
                try:
                    proc.wait(timeout=2)
                except subprocess.TimeoutExpired:
                    _kill_group(proc)
                    proc.wait()
            xserver.untrack(proc)
            proc.stdout.close()
        log = b"".join(chunks).decode(errors="replace")
        if err is None and proc.returncode != 0:
            rc = proc.returncode
            sig = -rc if rc < 0 else (rc - 128 if rc > 128 else None)
            if sig == signal.SIGFPE:
                err = "xfoil crashed (floating-point exception)"
            elif sig:
                err = f"xfoil died with signal {sig}"
            else:
                tail = [ln.strip() for ln in log.splitlines() if ln.strip()][-1:]
                err = f"xfoil exited with status {rc}" + (f" (its last output: {tail[0][:200]!r})" if tail else "")
        pacc = tmp / "p.txt"
        rows = parse_pacc(pacc.read_text(errors="replace")) if pacc.exists() else np.zeros((0, 7))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    n_reports = len(_CPMIN_INV.findall(log))
    if fresh:   # points reported after the one that triggered the stop are not counted
        n_reports, err = min(n_reports, n_marks), None
    flags = _split_points(log, n_cmds)[:min(n_reports, n_cmds)]
    return _Segment(log, rows, flags, err, timed_out, hung, time.monotonic() - t0, fresh)


def _plan_after(plan: Sequence, n_alphas: int) -> list:
    """The part of ``plan`` after its first ``n_alphas`` alpha items."""
    k = 0
    for i, item in enumerate(plan):
        if not isinstance(item, str):
            k += 1
            if k == n_alphas:
                return list(plan[i + 1:])
    return []


#: Give up on a polar after this many XFOIL crashes (each crash costs one point, see below).
MAX_CRASHES = 12


@dataclass
class _Sweep:
    """What the XFOIL runs of one polar gave so far (all passes together)."""

    got: dict = field(default_factory=dict)      # alpha -> (PACC row, Cp,min): first converged
    tried: dict = field(default_factory=dict)    # history key (see _history_keys) -> converged
    logs: list = field(default_factory=list)
    elapsed_s: float = 0.0
    crashes: int = 0
    hangs: int = 0
    fresh_starts: int = 0
    source: str = "xfoil"
    error: str | None = None      # why nothing could be computed (crash before the first ALFA)
    timed_out: bool = False


def _history_keys(plan: Sequence, n: int) -> list[tuple]:
    """For the first ``n`` alphas of ``plan`` as run in one fresh XFOIL: each point's history key,
    the alphas solved since the last cold start (the process start or an ``INIT``), itself last.

    XFOIL is deterministic, so a point with a key already tried gives the same answer again.
    ``INIT`` followed by ``ALFA a`` gives the values of a fresh XFOIL's first ``ALFA a`` (measured:
    S1223 at Re 50k-90k, 75 points, equal to the printed digits)."""
    keys: list[tuple] = []
    chain: list[float] = []
    for item in plan:
        if len(keys) == n:
            break
        if isinstance(item, str):
            chain = []
            continue
        chain.append(item)
        keys.append(tuple(chain))
    return keys


def _sweep(exe, xserver, name, xy, re, plan, ncrit, mach, panels, iterations, timeout_s,
           point_timeout_s, restart_after_failures, xtr, acc: _Sweep) -> _Sweep:
    """Run ``plan`` (alphas and :data:`INIT`), restarting XFOIL after crashes, hangs and (with
    ``restart_after_failures`` = k > 0) k non-converged points in a row; add its points to ``acc``.

    ``timeout_s`` is the time left for this plan [s]. Converged points are paired with PACC rows in
    order, by alpha; an alpha converged before (in ``acc`` or earlier in this plan) keeps its
    first value."""
    t_left = timeout_s
    while plan:
        seg = _run_segment(exe, xserver, name, xy, re, plan, ncrit, mach, panels,
                           iterations, t_left, point_timeout_s, restart_after_failures, xtr)
        acc.elapsed_s += seg.elapsed_s
        t_left -= seg.elapsed_s
        acc.logs.append(seg.log)
        if acc.source == "xfoil":
            acc.source = _xfoil_version(seg.log)
        alphas = [x for x in plan if not isinstance(x, str)]
        for key, (conv, _) in zip(_history_keys(plan, len(seg.flags)), seg.flags):
            acc.tried.setdefault(key, conv)
        j = 0
        for a, (conv, cp) in zip(alphas, seg.flags):
            if conv and j < len(seg.rows) and abs(seg.rows[j, 0] - a) < 5e-4:
                acc.got.setdefault(a, (seg.rows[j], cp))
                j += 1
        if seg.timed_out:
            acc.timed_out = True
            return acc
        rest: list = []
        if seg.fresh_start:
            acc.fresh_starts += 1
            rest = _plan_after(plan, len(seg.flags))
        elif seg.error is not None:
            acc.crashes += 1
            acc.hangs += seg.hung
            if not seg.flags and ".OPERva" not in seg.log:  # died before its first ALFA
                if not acc.got:
                    acc.error = seg.error
                    return acc
            elif acc.crashes <= MAX_CRASHES:
                # the alpha after the last reported one crashed: skip it, go on with the rest
                rest = _plan_after(plan, len(seg.flags) + 1)
        plan = rest
    return acc


def retry_plan(lost_deg: Sequence[float], requested_deg: Sequence[float]) -> list:
    """The plan of one retry round: the lost alphas in the order of fact c, those from the pivot
    of ``requested_deg`` up rising, then ``INIT`` and those below it falling.

    Measured on S1223 (points recovered of the 5, 9, 17 and 49 the plain sweep lost at Re 30k,
    60k, 90k and 50k): this plan with a fresh XFOIL after 2 failures in a row recovered 2, 4, 7
    and 41; with a fresh XFOIL after every failure 1, 4, 4 and 41; every lost point solved cold
    after ``INIT`` (at 60k, 90k, 50k) 3, 4 and 31. SD7037 at 60k: 3 of 3 with this plan."""
    pivot = sweep_order(sorted(set(requested_deg)))[0][0]
    lost = sorted(set(lost_deg))
    up = [a for a in lost if a >= pivot]
    down = [a for a in reversed(lost) if a < pivot]
    return up + ([INIT] + down if up and down else down)


def _unknown_part(plan: Sequence, restart_after: int, tried: dict) -> list:
    """``plan`` without the runs of points that would be solved from histories already tried.

    XFOIL is deterministic, so a point whose history key (see :func:`_history_keys`) was tried
    gives the answer it gave before. Following the fresh starts that ``restart_after``
    consecutive failures would cause, a block of the plan (up to an ``INIT``) is cut at each
    such fresh start into segments. A segment whose every point was tried is left out while
    it leads its block (the next segment starts cold either way: after the fresh start, or at
    the start of the plan or after an ``INIT``); a block tried throughout is left out whole.
    From the first point never tried (or never reported: a crash or hang) the rest of its
    block is kept, since what follows depends on how that point ends. Returns the plan left
    (an empty list when every point is known)."""
    blocks: list[list] = [[]]
    for item in plan:
        if isinstance(item, str):
            blocks.append([])
        else:
            blocks[-1].append(item)
    out: list = []
    for block in blocks:
        start, chain, consec = 0, [], 0
        for i, a in enumerate(block):
            chain.append(a)
            conv = tried.get(tuple(chain))
            if conv is None:
                break
            consec = 0 if conv else consec + 1
            if restart_after and consec >= restart_after:
                start, chain, consec = i + 1, [], 0
        else:
            start = len(block)
        rest = block[start:]
        if rest:
            out += ([INIT] if out else []) + rest
    return out


#: Stop the retry rounds of the automatic second pass after this many (a safety bound).
MAX_RETRY_ROUNDS = 6


def run_xfoil_polar(foil, re: float, alphas_deg: Iterable[float], ncrit: float = 9.0,
                    mach: float = 0.0, panels: int | None = 160,
                    timeout_s: float = DEFAULT_TIMEOUT_S, iterations: int = 100,
                    xserver: XServer | None = None, tag: object = None,
                    retry: bool = False,
                    point_timeout_s: float = DEFAULT_POINT_TIMEOUT_S,
                    restart_after_failures: int | None = None,
                    xtr: tuple[float, float] = (1.0, 1.0)) -> PolarRun:
    """Run one XFOIL polar of ``foil`` at Reynolds number ``re`` over ``alphas_deg`` (degrees).

    ``foil`` is an :class:`~airfoil_tool.geometry.Airfoil` (anything with ``name`` and an
    (N, 2) ``coords`` array in Selig order). ``panels``: node count for ``PPAR N`` + ``PANE``,
    or None to analyse the given nodes as they are (XFLR5's way). ``ncrit`` is the e^N
    transition amplification, ``mach`` the free-stream Mach number (Karman-Tsien in XFOIL),
    ``iterations`` the viscous Newton iteration limit per point, ``timeout_s`` the wall limit
    of the whole polar (seconds), ``xtr`` the forced transition x/c (top, bottom; 1 = free).
    The nodes handed to XFOIL are :func:`~airfoil_tool.polars.identity.analysis_coordinates`.
    Without ``xserver`` a private one is started for this call.

    The Debian build traps floating-point exceptions, so XFOIL sometimes dies (SIGFPE) in the
    middle of a sweep; on a diverged solution it can also loop forever (caught when no point
    finishes within ``point_timeout_s`` seconds). The point being solved then counts as
    non-converged and a fresh XFOIL continues the sweep from the next alpha (at most
    :data:`MAX_CRASHES` times per polar; ``info["restarts"]``, ``info["hangs"]`` count them).
    With ``restart_after_failures`` = k > 0 the process is stopped after k consecutive
    non-converged points and a fresh XFOIL goes on with the next alpha (``info["fresh_starts"]``):
    the diverged boundary layers of a failed point can spoil the rest of the sweep (S1223 at
    Re 50k lost all 49 points that way).

    Default (``restart_after_failures=None``): one plain sweep (k = 0). If it lost more than
    :data:`AUTO_FRESH_FRACTION` of the points (and at least 3), retry rounds follow. Each round
    solves only the alphas still lost (:func:`retry_plan`: up from the pivot, then down) with
    k = :data:`RESTART_AFTER_FAILURES`, and its converged points join the polar (an alpha keeps
    its first converged value). A round leaves out the runs of points it would solve from a
    history already tried (the alphas solved since the last cold start; XFOIL is deterministic, so
    they would give the same answers: :func:`_unknown_part`). The rounds stop after a round that
    converged no new point, when nothing is lost, when nothing is left to try, when the time is up
    (the points so far are kept; a plain sweep out of time fails the polar) or after
    :data:`MAX_RETRY_ROUNDS` rounds. ``info["passes"]`` is the number of sweeps run
    (1 + rounds), ``info["retried"]`` the alphas the rounds solved (summed over them),
    ``info["recovered"]`` the points the rounds added; restarts, hangs and fresh
    starts are counted over all passes. Measured (S1223, Re 60k, 49 alphas): 40 points from the
    plain sweep, 44 after one round of its 9 lost alphas, where the whole sweep run again with
    k = 2 gave 41.
    With ``retry`` every alpha still non-converged after the sweeps is solved once more right
    after ``INIT`` (a cold start; XFLR5 re-initialises the boundary layers after a failure).

    Returns a :class:`PolarRun`: its ``polar`` holds only converged points (non-converged
    ones are counted in ``polar.n_failed``); on timeout or when nothing converged ``polar`` is
    None and ``error`` says why. Raises :class:`EnvironmentProblem` if xfoil/Xvfb is missing.
    """
    exe = find_xfoil()
    if xserver is None:
        with _terminate_as_interrupt(), XServer() as xs:
            return run_xfoil_polar(foil, re, alphas_deg, ncrit, mach, panels, timeout_s,
                                   iterations, xserver=xs, tag=tag, retry=retry,
                                   point_timeout_s=point_timeout_s,
                                   restart_after_failures=restart_after_failures, xtr=xtr)
    name, xy = analysis_coordinates(foil)
    re = check_reynolds([re], "re")[0]
    if panels is None and len(xy) > MAX_RAW_NODES:
        raise InputError(f"'{name}' has {len(xy)} nodes; XFOIL takes at most {MAX_RAW_NODES} "
                         "(give a panel count)", field="panels")
    plan = sweep_plan(list(alphas_deg))
    requested = sorted({x for x in plan if not isinstance(x, str)})

    def run(p: list, k: int, acc: _Sweep) -> _Sweep:
        return _sweep(exe, xserver, name, xy, re, p, ncrit, mach, panels, iterations,
                      timeout_s - acc.elapsed_s, point_timeout_s, k, xtr, acc)

    auto = restart_after_failures is None
    s = run(plan, 0 if auto else restart_after_failures, _Sweep())
    info: dict = {}
    lost = [a for a in requested if a not in s.got]
    if auto and s.error is None and not s.timed_out \
            and len(lost) > max(2, AUTO_FRESH_FRACTION * len(requested)):
        passes, retried, n_first = 1, 0, len(s.got)
        while lost and passes <= MAX_RETRY_ROUNDS:
            rplan = _unknown_part(retry_plan(lost, requested), RESTART_AFTER_FAILURES, s.tried)
            if not rplan:
                break
            n_before = len(s.got)
            s = run(rplan, RESTART_AFTER_FAILURES, s)
            passes += 1
            retried += sum(not isinstance(x, str) for x in rplan)
            lost = [a for a in requested if a not in s.got]
            if s.timed_out or len(s.got) == n_before:
                break
        s.timed_out = False          # a retry round out of time keeps the points so far
        info = {"passes": passes, "retried": retried, "recovered": len(s.got) - n_first}
    if retry and s.error is None and not s.timed_out and s.elapsed_s < timeout_s:
        # XFLR5-style recovery: each non-converged alpha once more, right after INIT
        # (a failed point leaves boundary layers that spoil the following ones).
        pivot = sweep_order(requested)[0][0]
        miss = ([a for a in requested if a >= pivot and a not in s.got]
                + [a for a in reversed(requested) if a < pivot and a not in s.got])
        if miss:
            s = run([x for a in miss for x in (INIT, a)], 0, s)
    return _polar_run(name, re, xy, requested, s, tag, timeout_s, mach, ncrit, panels, xtr, info)


def _polar_run(name, re, xy, requested, s: _Sweep, tag, timeout_s, mach, ncrit, panels, xtr,
               info: dict) -> PolarRun:
    """The :class:`PolarRun` of the points in ``s``."""
    n_attempted = len(requested)
    log = "\n".join(s.logs)
    if s.timed_out:
        return PolarRun(name, re, None, n_attempted, s.elapsed_s,
                        f"timed out after {timeout_s:g} s", log, tag)
    if s.error is not None:
        return PolarRun(name, re, None, n_attempted, s.elapsed_s, s.error, log, tag)
    if not s.got:
        if "Minimum Inviscid Cp" not in log:
            reason = "xfoil produced no result (bad coordinates?)"
        else:
            reason = f"no point converged (0/{n_attempted})"
        return PolarRun(name, re, None, n_attempted, s.elapsed_s, reason, log, tag,
                        dict(info) if info else {})
    keys = sorted(s.got)
    arr = np.vstack([s.got[k][0] for k in keys])
    cps = [s.got[k][1] for k in keys]
    pol = make_polar(name, re, arr, cps, mach=mach, ncrit=ncrit,
                     panels=(int(panels) if panels is not None else len(xy)),
                     source=s.source, n_failed=n_attempted - len(keys), xtr=xtr)
    return PolarRun(name, re, pol, n_attempted, s.elapsed_s, None, log, tag,
                    {"restarts": s.crashes, "hangs": s.hangs, "fresh_starts": s.fresh_starts,
                     **info})


# --------------------------------------------------------------------------- batch


@dataclass(frozen=True)
class PolarJob:
    """One polar to compute: ``foil`` (Airfoil), ``re`` (-), ``alphas_deg``; ``tag`` is the caller's.

    ``timeout_s`` overrides the batch's per-polar wall-time limit for this job [s].
    """

    foil: object
    re: float
    alphas_deg: tuple[float, ...]
    tag: object = None
    timeout_s: float | None = None


def default_workers() -> int:
    """One XFOIL per core."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)


def run_xfoil_batch(jobs: Sequence[PolarJob], *, ncrit: float = 9.0, mach: float = 0.0,
                    panels: int | None = 160, timeout_s: float = DEFAULT_TIMEOUT_S,
                    iterations: int = 100, workers: int | None = None, retry: bool = False,
                    point_timeout_s: float = DEFAULT_POINT_TIMEOUT_S,
                    on_done: Callable[[PolarRun], None] | None = None,
                    xtr: tuple[float, float] = (1.0, 1.0)) -> list[PolarRun]:
    """Run many polars, ``workers`` XFOIL processes at a time (default: one per core), sharing one Xvfb.

    Returns one :class:`PolarRun` per job, in job order. A failed run (timeout, crash, nothing
    converged) is returned with ``error`` set; the others carry on. ``on_done`` is called once
    per finished run, from the worker thread that ran it (use it for a progress bar).
    """
    find_xfoil()
    jobs = list(jobs)
    if not jobs:
        return []
    n = max(1, min(int(workers or default_workers()), len(jobs)))
    with _terminate_as_interrupt(), XServer() as xs:
        def one(job: PolarJob) -> PolarRun:
            try:
                tmo = timeout_s if job.timeout_s is None else job.timeout_s
                r = run_xfoil_polar(job.foil, job.re, job.alphas_deg, ncrit, mach, panels,
                                    tmo, iterations, xserver=xs, tag=job.tag,
                                    retry=retry, point_timeout_s=point_timeout_s, xtr=xtr)
            except InputError as e:
                r = PolarRun(getattr(job.foil, "name", "?"), job.re, None,
                             len(set(job.alphas_deg)), 0.0, str(e), "", job.tag)
            if on_done is not None:
                on_done(r)
            return r

        if n == 1:
            return [one(j) for j in jobs]
        ex = ThreadPoolExecutor(max_workers=n)
        try:
            return list(ex.map(one, jobs))
        except BaseException:
            with _shielded():             # interrupted: stop everything before going on
                xs.cancel()
                ex.shutdown(wait=True, cancel_futures=True)
                xs.close()
            raise
        finally:
            ex.shutdown(wait=True)
