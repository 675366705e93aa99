"""Figures drawn in forked workers: the same files as drawn one by one, errors raised here, no process left."""

from __future__ import annotations

import errno
import multiprocessing as mp

import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.geometry import load_foil
from airfoil_tool.plots.geometry import plot_outlines
from airfoil_tool.plots.parallel import draw_figures


def _jobs(folder):
    foils = [load_foil(f) for f in ("s1223", "sd7037", "franky")]
    return [lambda i=i: plot_outlines(foils[: i + 1], folder / f"f{i}.png", title=f"{i + 1} foils")
            for i in range(3)]


@pytest.mark.slow
def test_invariant_figures_drawn_in_parallel_are_the_bytes_drawn_one_by_one(tmp_path):
    (tmp_path / "one").mkdir()
    (tmp_path / "par").mkdir()
    draw_figures(_jobs(tmp_path / "one"), workers=1)
    draw_figures(_jobs(tmp_path / "par"), workers=2)
    for i in range(3):
        one, par = (tmp_path / d / f"f{i}.png" for d in ("one", "par"))
        assert one.read_bytes() == par.read_bytes() and one.stat().st_size > 1000
    assert mp.active_children() == []


@pytest.mark.slow
def test_robust_a_worker_error_is_raised_here_with_its_type_and_location(tmp_path):
    def bad_input():
        raise InputError("unknown figure format '.jpgx'", path=tmp_path / "x.jpgx", field="path")

    def disk_full():
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "y.png"))

    with pytest.raises(InputError) as e:
        draw_figures([_jobs(tmp_path)[0], bad_input], workers=2)
    assert e.value.path == str(tmp_path / "x.jpgx") and e.value.field == "path"
    assert (tmp_path / "f0.png").is_file()                  # the other jobs still finish
    with pytest.raises(OSError) as e2:
        draw_figures([disk_full, disk_full], workers=2)
    assert e2.value.errno == errno.ENOSPC and e2.value.filename == str(tmp_path / "y.png")
    assert mp.active_children() == []


@pytest.mark.slow
@pytest.mark.parametrize("workers", [1, 2])
def test_invariant_the_callers_work_meanwhile_runs_once_and_its_result_comes_back_with_the_figures(tmp_path, workers):
    import os

    parent = os.getpid()
    seen = []

    def meanwhile():
        seen.append(os.getpid())
        (tmp_path / "data.txt").write_text("written by the caller")
        return "sections"

    got = draw_figures(_jobs(tmp_path), workers=workers, meanwhile=meanwhile)
    assert got == "sections" and seen == [parent]          # in this process, once
    assert all((tmp_path / f"f{i}.png").stat().st_size > 1000 for i in range(3))   # every figure drawn
    assert (tmp_path / "data.txt").read_text() == "written by the caller"
    assert mp.active_children() == []


def test_robust_an_error_of_the_callers_work_stops_the_workers_and_is_raised(tmp_path):
    def meanwhile():
        raise InputError("cannot write the data", path=tmp_path / "d.csv")

    with pytest.raises(InputError, match="cannot write the data"):
        draw_figures(_jobs(tmp_path), workers=2, meanwhile=meanwhile)
    assert mp.active_children() == []


# ------------------------------------------------------------- the drawing process (start_drawing)

def _outline_jobs(payload):
    """A batch handed to the drawing process: (foil ids, folder, tag) -> one outline figure per id."""
    ids, folder, tag = payload
    foils = [load_foil(f) for f in ids]
    return [lambda i=i: plot_outlines(foils[: i + 1], folder / f"{tag}{i}.png", title=f"{i + 1} foils")
            for i in range(len(foils))]


def _pid_jobs(payload):
    """Jobs that write the pid and niceness of the process that runs them."""
    folder, tag, n = payload
    import os

    def job(i):
        (folder / f"{tag}{i}.txt").write_text(f"{os.getpid()} {os.nice(0)}")
    return [lambda i=i: job(i) for i in range(n)]


def _frozen_jobs(payload):
    """A job that writes how many objects its process's collector still walks; ``payload`` is
    (folder, data), the data made in the drawing process when it reads the batch."""
    import gc

    folder, data = payload
    return [lambda: (folder / "walked.txt").write_text(f"{len(gc.get_objects())} {len(data)}")]


def _bad_jobs(payload):
    raise InputError("no such figure", field=payload)


def _pid_alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:          # a zombie (not reaped yet) is gone as well
        return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.slow
def test_invariant_batches_handed_to_the_drawing_process_are_the_bytes_drawn_here(tmp_path):
    from airfoil_tool.plots.parallel import start_drawing

    ids = ("s1223", "sd7037", "franky")
    (tmp_path / "here").mkdir()
    for job in _outline_jobs((ids, tmp_path / "here", "f")):
        job()
    (tmp_path / "there").mkdir()
    first = _outline_jobs((ids[:1], tmp_path / "there", "a"))       # closures, known at the start
    drawing = start_drawing([first])
    if drawing is None:
        pytest.skip("no fork or one core: the caller draws itself")
    drawing.submit(_outline_jobs, (ids, tmp_path / "there", "f"))   # pickled, made later
    drawing.wait()
    for i in range(3):
        assert (tmp_path / "there" / f"f{i}.png").read_bytes() == (tmp_path / "here" / f"f{i}.png").read_bytes()
    assert (tmp_path / "there" / "a0.png").read_bytes() == (tmp_path / "here" / "f0.png").read_bytes()
    assert mp.active_children() == []


@pytest.mark.slow
def test_invariant_each_batch_runs_in_its_own_process_at_its_priority(tmp_path):
    import os

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([_pid_jobs((tmp_path, "a", 2)), _pid_jobs((tmp_path, "b", 1))], nice=3)
    if drawing is None:
        pytest.skip("no fork or one core")
    drawing.submit(_pid_jobs, (tmp_path, "c", 2), nice=0)
    drawing.submit(_pid_jobs, (tmp_path, "d", 1), nice=7)
    drawing.wait()
    got = {p.stem: tuple(int(x) for x in p.read_text().split()) for p in tmp_path.glob("*.txt")}
    base = os.nice(0)
    assert got["a0"] == got["a1"] and got["c0"] == got["c1"]                 # one process per batch
    assert len({got[k][0] for k in ("a0", "b0", "c0", "d0")} | {os.getpid()}) == 5
    assert [got[k][1] - base for k in ("a0", "b0", "c0", "d0")] == [3, 3, 0, 7]


@pytest.mark.slow
def test_robust_an_error_in_a_handed_batch_is_raised_here_and_the_others_still_finish(tmp_path):
    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([_pid_jobs((tmp_path, "a", 1))])
    if drawing is None:
        pytest.skip("no fork or one core")
    drawing.submit(_bad_jobs, "figure")
    drawing.submit(_pid_jobs, (tmp_path, "b", 1))
    with pytest.raises(InputError, match="no such figure") as e:
        drawing.wait()
    assert e.value.field == "figure"
    assert (tmp_path / "a0.txt").is_file() and (tmp_path / "b0.txt").is_file()
    assert mp.active_children() == []


def _sleep_jobs(payload):
    folder, n = payload
    import os
    import time

    def job(i):
        tmp = folder / f"s{i}.pid.part"          # written whole, then renamed: read only when complete
        tmp.write_text(str(os.getpid()))
        os.replace(tmp, folder / f"s{i}.pid")
        time.sleep(60)
    return [lambda i=i: job(i) for i in range(n)]


@pytest.mark.slow
def test_robust_stop_ends_the_drawing_process_and_every_batch_it_draws(tmp_path):
    import time

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([_sleep_jobs((tmp_path, 1))])
    if drawing is None:
        pytest.skip("no fork or one core")
    try:
        (tmp_path / "x").mkdir()
        drawing.submit(_sleep_jobs, (tmp_path / "x", 1))
        t0 = time.monotonic()
        while not ((tmp_path / "s0.pid").exists() and (tmp_path / "x" / "s0.pid").exists()):
            assert time.monotonic() - t0 < 30
            time.sleep(0.05)
        pids = [int((tmp_path / "s0.pid").read_text()), int((tmp_path / "x" / "s0.pid").read_text())]
        assert all(_pid_alive(p) for p in pids)
    finally:
        drawing.stop()
    t0 = time.monotonic()
    while any(_pid_alive(p) for p in pids) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert not any(_pid_alive(p) for p in pids)       # the batches die with the drawing process
    assert mp.active_children() == []


@pytest.mark.slow
def test_invariant_the_caller_never_imports_matplotlib(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from pathlib import Path\n"
        "from airfoil_tool.geometry import load_foil\n"
        "from airfoil_tool.plots.parallel import start_drawing\n"
        "import test_plots_parallel as T\n"
        f"d = start_drawing([T._outline_jobs((('s1223',), Path({str(tmp_path)!r}), 'f'))])\n"
        "if d is None:\n"
        "    print('none')\n"
        "else:\n"
        "    d.wait()\n"
        "    print('matplotlib' in sys.modules)\n")
    from pathlib import Path

    env = dict(__import__("os").environ, PYTHONPATH=str(Path(__file__).parent) + ":" + str(Path(__file__).parents[1]))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    if r.stdout.strip() == "none":
        pytest.skip("no fork or one core")
    assert r.stdout.strip() == "False" and (tmp_path / "f0.png").stat().st_size > 1000


@pytest.mark.slow
def test_robust_a_drawing_process_killed_midway_is_reported_by_wait_not_by_submit(tmp_path):
    import os
    import signal

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([_pid_jobs((tmp_path, "a", 1))])
    if drawing is None:
        pytest.skip("no fork or one core")
    os.kill(drawing._proc.pid, signal.SIGKILL)
    drawing._proc.join()
    drawing.submit(_pid_jobs, (tmp_path, "b", 1))        # no broken pipe raised here
    with pytest.raises(RuntimeError, match="ended before it had drawn every figure"):
        drawing.wait()
    assert mp.active_children() == []


@pytest.mark.slow
def test_invariant_a_batch_inherits_its_parents_objects_frozen_and_this_process_collects_as_before(tmp_path):
    import gc

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([])
    if drawing is None:
        pytest.skip("no fork or one core")
    assert gc.get_freeze_count() == 0     # given back here once the drawing process was forked
    drawing.submit(_frozen_jobs, (tmp_path, [[i] for i in range(50_000)]))   # 50,000 lists made there
    drawing.wait()
    walked, made = map(int, (tmp_path / "walked.txt").read_text().split())
    # the drawing process froze what it holds, the lists it read included, before forking the batch
    assert made == 50_000 and walked < 20_000
    assert gc.get_freeze_count() == 0
    assert mp.active_children() == []


def _digest_jobs(payload):
    """A job that writes the SHA-1 of the bytes it was sent, under its tag."""
    import hashlib

    folder, tag, blob = payload
    return [lambda: (folder / f"{tag}.txt").write_text(hashlib.sha1(blob).hexdigest())]


@pytest.mark.slow
def test_robust_submit_returns_while_the_drawing_process_cannot_read_and_every_byte_arrives_in_order(tmp_path):
    import hashlib
    import os
    import signal
    import threading

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([])
    if drawing is None:
        pytest.skip("no fork or one core")
    os.kill(drawing._proc.pid, signal.SIGSTOP)         # it reads nothing until continued
    blobs = [os.urandom(3_000_000), os.urandom(2_000_000)]
    done = threading.Event()

    def submit_both():
        for tag, blob in zip("ab", blobs):
            drawing.submit(_digest_jobs, (tmp_path, tag, blob))
        done.set()

    threading.Thread(target=submit_both, daemon=True).start()
    returned = done.wait(30)            # a submit that writes the pipe itself would wait for ever here
    os.kill(drawing._proc.pid, signal.SIGCONT)
    drawing.wait()
    assert returned
    for tag, blob in zip("ab", blobs):
        assert (tmp_path / f"{tag}.txt").read_text() == hashlib.sha1(blob).hexdigest()
    assert mp.active_children() == []


@pytest.mark.slow
def test_robust_stop_ends_a_drawing_process_whose_pipe_is_full(tmp_path):
    import os
    import signal

    from airfoil_tool.plots.parallel import start_drawing

    drawing = start_drawing([])
    if drawing is None:
        pytest.skip("no fork or one core")
    os.kill(drawing._proc.pid, signal.SIGSTOP)
    drawing.submit(_digest_jobs, (tmp_path, "a", os.urandom(2_000_000)))
    drawing.stop()                       # the pending write fails once the reader is killed
    assert drawing._sending is None and not drawing._proc.is_alive()
    assert not (tmp_path / "a.txt").exists()
    assert mp.active_children() == []


@pytest.mark.slow
def test_robust_a_signal_while_wait_still_writes_ends_the_drawing_process_at_once(tmp_path):
    import subprocess
    import sys
    import textwrap

    from conftest import REPO

    script = textwrap.dedent("""
        import os, pathlib, signal, sys, threading
        from airfoil_tool.plots.parallel import start_drawing
        sys.path.insert(0, "tests")
        from test_plots_parallel import _digest_jobs

        errors = []
        threading.excepthook = lambda a: errors.append(a.exc_type.__name__)
        drawing = start_drawing([])
        if drawing is None:
            print("none"); sys.exit()
        os.kill(drawing._proc.pid, signal.SIGSTOP)          # so the write below stays pending
        drawing.submit(_digest_jobs, (pathlib.Path(sys.argv[1]), "a", os.urandom(4_000_000)))

        def interrupt(signum, frame):
            raise KeyboardInterrupt
        signal.signal(signal.SIGALRM, interrupt)
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        try:
            drawing.wait()
        except KeyboardInterrupt:
            print("interrupted", drawing._proc.is_alive(), errors)
    """)
    r = subprocess.run([sys.executable, "-c", script, str(tmp_path)], cwd=REPO, capture_output=True,
                       text=True, timeout=60)
    if r.stdout.strip() == "none":
        pytest.skip("no fork or one core")
    assert r.stdout.strip() == "interrupted False []", r.stderr[-2000:]
