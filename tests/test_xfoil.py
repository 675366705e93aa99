"""XFOIL backend: known values, symmetry, failure handling, the `airfoil polar` command."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, needs_xfoil, run_cli, xfoil_available
from procs import alive, children

from airfoil_tool.errors import EnvironmentProblem
from airfoil_tool.geometry import naca4, write_selig
from airfoil_tool.polars import xfoil as X


# ----------------------------------------------------------------- parsing (no xfoil needed)

_LOG = """
.OPERva   c>  a =  0.000 ...
.OPERva   c>    Minimum Inviscid Cp = -0.6142   at x =  0.1457
  Minimum Viscous  Cp = -0.9412   at x =  0.0040
 VISCAL:  Convergence failed
.OPERva   c>    Minimum Inviscid Cp =-26.3823   at x =  0.0003
  Minimum Viscous  Cp = -0.8945   at x =  0.0694
.OPERva   c>    Minimum Inviscid Cp = -1.2000   at x =  0.0100
  Minimum Viscous  Cp = -1.5000   at x =  0.0040
"""


def test_golden_split_points_pairs_cpmn_reports_with_alfa_commands():
    flags = X._split_points(_LOG, 4)
    assert flags[0] == (True, -0.9412)
    assert flags[1][0] is False                    # "Convergence failed" before the 2nd report
    assert flags[2] == (True, -1.5)
    assert flags[3][0] is False and np.isnan(flags[3][1])   # no report: counted as failed


def test_invariant_sweep_goes_up_from_zero_then_down_after_init():
    plan = X.sweep_plan([-1, 2, 0, 1, -2])
    assert plan == [0, 1, 2, X.INIT, 0, -1, -2]
    assert X.sweep_plan([3, 5, 4]) == [3, 4, 5]          # nothing below the pivot: no down sweep
    assert X._plan_after(plan, 4) == [-1, -2]            # after the 4th alpha (the re-solved 0)


def test_golden_parse_pacc_rows():
    text = """ Mach =   0.000     Re =     0.060 e 6     Ncrit =   9.000  9.000

   alpha    CL        CD       CDp       CM     Top_Xtr  Bot_Xtr  Top_Itr  Bot_Itr
  ------ -------- --------- --------- -------- -------- -------- -------- --------
   0.000   0.0771   0.02110   0.00859  -0.0408   0.9865   1.0000   2.6017 160.0000
  -2.000  -0.1124   0.02285   0.00844  -0.0420   1.0000   0.1563   1.0000 103.5066
"""
    rows = X.parse_pacc(text)
    assert rows.shape == (2, 7)
    assert rows[1, 0] == -2.0 and rows[1, 6] == 0.1563


# ----------------------------------------------------------------- real XFOIL


@needs_xfoil
def test_golden_naca0012_re1e6_alpha4():
    """Textbook XFOIL result for NACA 0012, Re 1e6, Ncrit 9: CL ~ 0.43, CD ~ 0.0073."""
    run = X.run_xfoil_polar(naca4("0012"), 1e6, [4.0], ncrit=9)
    assert run.error is None and run.polar.n_failed == 0
    row = run.polar.data.to_frame().iloc[0]
    assert row.cl == pytest.approx(0.43, abs=0.015)
    assert row.cd == pytest.approx(0.0073, abs=0.0004)
    assert -2.0 < row.cpmin < -1.0                     # suction peak near the LE at 4 deg
    assert run.polar.source.startswith("xfoil 6.")
    assert run.polar.panels == 160


@needs_xfoil
def test_invariant_symmetric_foil_cl_is_odd_in_alpha():
    run = X.run_xfoil_polar(naca4("0012"), 2e5, [-5, -2.5, 0, 2.5, 5])
    d = run.polar.data.to_frame().set_index("alpha_deg")
    assert len(d) == 5
    for a in (2.5, 5.0):
        assert d.cl[-a] == pytest.approx(-d.cl[a], abs=0.01)
        assert d.cd[-a] == pytest.approx(d.cd[a], rel=0.02)
    assert abs(d.cl[0.0]) < 0.01


@needs_xfoil
def test_invariant_raw_panels_use_the_file_nodes():
    foil = naca4("0012", n=101)
    run = X.run_xfoil_polar(foil, 5e5, [2.0], panels=None)
    assert run.polar.panels == len(foil.coords)
    ref = X.run_xfoil_polar(foil, 5e5, [2.0], panels=160)
    assert run.polar.data["cl"][0] == pytest.approx(ref.polar.data["cl"][0], abs=0.01)


@needs_xfoil
def test_robust_tiny_timeout_fails_alone_while_others_complete():
    foil = naca4("0012")
    jobs = [X.PolarJob(foil, 3e5, (0.0, 2.0), tag="a"),
            X.PolarJob(foil, 4e5, tuple(np.arange(0, 10.1, 0.5)), tag="slow", timeout_s=0.02),
            X.PolarJob(foil, 5e5, (0.0, 2.0), tag="c")]
    seen = []
    runs = X.run_xfoil_batch(jobs, workers=2, on_done=lambda r: seen.append(r.tag))
    assert [r.tag for r in runs] == ["a", "slow", "c"]
    assert runs[1].polar is None and "timed out" in runs[1].error
    assert runs[0].n_converged == 2 and runs[2].n_converged == 2
    assert sorted(seen) == ["a", "c", "slow"]


# ----------------------------------------------------------------- the CLI


@needs_xfoil
def test_e2e_cli_writes_readable_xflr5_files_and_resumes(tmp_path):
    from airfoil_tool.polars.formats import read_polar

    dat = write_selig(naca4("0012"), tmp_path / "n12.dat")
    out = tmp_path / "pol"
    r = run_cli("polar", dat, "--re", "100k,200k", "--alpha", "-2:2:2", "-o", out)
    assert r.returncode == 0, r.stderr
    files = sorted((out / "n12").glob("*.txt"))
    # the polar is named by the foil id (the file stem), not the name line "NACA 0012"
    assert [f.name for f in files] == ["n12_T1_Re0.100_M0.00_N9.0.txt", "n12_T1_Re0.200_M0.00_N9.0.txt"]
    p = read_polar(files[0])
    assert p.foil == "n12" and p.re == 100000 and list(p.data["alpha_deg"]) == [-2.0, 0.0, 2.0]
    assert p.data["cl"][0] == pytest.approx(-p.data["cl"][2], abs=0.01)
    assert np.all(p.data["cpmin"] < 0)
    assert "3/3" in r.stdout
    again = run_cli("polar", dat, "--re", "100k,200k", "--alpha", "-2:2:2", "-o", out)
    assert again.returncode == 0 and again.stdout.count("skipped") == 2


@needs_xfoil
def test_robust_cli_timeout_reports_failure_and_writes_nothing(tmp_path):
    dat = write_selig(naca4("0012"), tmp_path / "n12.dat")
    r = run_cli("polar", dat, "--re", "1e5", "--alpha", "0:10:0.5", "--timeout", "0.02",
                "-o", tmp_path / "o")
    assert r.returncode == 1
    assert "timed out" in r.stderr and "FAILED" in r.stdout
    assert not list((tmp_path / "o").rglob("*.txt"))


def _cli_with_path(path_dirs: list[Path], *args):
    env = dict(os.environ, PATH=os.pathsep.join(map(str, path_dirs)), PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "airfoil_tool", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, env=env, timeout=60)


@pytest.mark.slow
def test_robust_xfoil_missing_is_an_environment_failure_exit_3(tmp_path):
    r = _cli_with_path([tmp_path], "polar", "sd7037", "--re", "1e5", "-o", tmp_path / "o")
    assert r.returncode == 3
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "xfoil is not installed" in lines[0]
    assert "apt-get install xfoil xvfb xauth" in lines[0]
    assert not (tmp_path / "o").exists()


@needs_xfoil
def test_robust_xvfb_missing_is_an_environment_failure_exit_3(tmp_path):
    (tmp_path / "xfoil").symlink_to(shutil.which("xfoil"))
    r = _cli_with_path([tmp_path], "polar", "sd7037", "--re", "1e5", "-o", tmp_path / "o")
    assert r.returncode == 3
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Xvfb" in lines[0] and "apt-get install" in lines[0]


def test_robust_library_raises_environment_problem_without_xfoil(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(EnvironmentProblem, match="apt-get install xfoil"):
        X.run_xfoil_polar(naca4("0012"), 1e5, [0])


def test_robust_cli_bad_options_exit_2(tmp_path):
    from inproc import invoke

    r = invoke("polar", "sd7037", "--re", "-5", "-o", tmp_path)
    assert r.returncode == 2 and "--re" in r.stderr
    r = invoke("polar", "sd7037", "--re", "1e5", "--panels", "lots", "-o", tmp_path)
    assert r.returncode == 2 and "--panels" in r.stderr
    r = invoke("polar", "nosuchfoil", "--re", "1e5", "-o", tmp_path)
    assert r.returncode == 2 and "nosuchfoil" in r.stderr


_MOCK = r'''#!{python}
# A stand-in for xfoil: reads the script, answers each ALFA like XFOIL 6.99 does.
import os, signal, sys, time
lines = sys.stdin.read().splitlines()
pacc = lines[lines.index("PACC") + 1]
out = sys.stdout
out.write(" XFOIL         Version 6.99\n.OPERva   c>  \n"); out.flush()
rows = []
bad = 0   # consecutive failures; from 2 on every point fails (diverged boundary layers)
def save():
    with open(pacc, "w") as f:
        f.write("   alpha    CL        CD       CDp       CM     Top_Xtr  Bot_Xtr  Top_Itr  Bot_Itr\n")
        f.write("  ------ -------- --------- --------- -------- -------- -------- -------- --------\n")
        for a in rows:
            f.write(f"  {{a:6.3f}}  {{0.1 * a:7.4f}}   0.01000   0.00500  -0.0100   0.5000   0.6000   1.0  160.0\n")
for ln in lines:
    if not ln.startswith("ALFA "):
        continue
    a = float(ln.split()[1])
    if a == 2.0 and not os.path.exists("{marker}"):
        open("{marker}", "w").close()
        time.sleep(60)                      # hangs the first time it sees alpha 2
    if a == -1.0:
        os.kill(os.getpid(), signal.SIGFPE)
    if a in (3.0, 5.0, 6.0) or bad >= 2:
        bad += 1
        out.write(" VISCAL:  Convergence failed\n")
    else:
        bad = 0
        rows.append(a); save()
    out.write(f".OPERva   c>    Minimum Inviscid Cp = -1.0000   at x =  0.1000\n")
    out.write(f"  Minimum Viscous  Cp = {{-1 - a / 10:7.4f}}   at x =  0.0100\n")
    out.flush()
'''


@pytest.mark.slow
def test_robust_hung_and_crashed_points_are_skipped_and_the_sweep_goes_on(tmp_path, monkeypatch):
    """A hang (no point finishes) and a SIGFPE each cost one point; a fresh XFOIL goes on.
    After two failed points in a row a fresh XFOIL continues (the mock would fail forever)."""
    bindir = tmp_path / "bin"
    bindir.mkdir()
    mock = bindir / "xfoil"
    mock.write_text(_MOCK.format(python=sys.executable, marker=tmp_path / "hung-once"))
    mock.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    run = X.run_xfoil_polar(naca4("0012"), 1e5, range(-2, 8), point_timeout_s=1.0,
                            restart_after_failures=2)
    assert run.error is None
    # plan 0 1 2(hang) | 3(fail) 4 5(fail) 6(fail) | 7 INIT 0 -1(crash) | -2
    assert list(run.polar.data["alpha_deg"]) == [-2.0, 0.0, 1.0, 4.0, 7.0]
    assert run.polar.n_failed == 5
    assert run.info == {"restarts": 2, "hangs": 1, "fresh_starts": 1}
    assert run.polar.data["cpmin"].tolist() == pytest.approx([-0.8, -1.0, -1.1, -1.4, -1.7])
    assert run.polar.data["cl"].tolist() == pytest.approx([-0.2, 0.0, 0.1, 0.4, 0.7])


def test_robust_an_xfoil_that_exits_with_an_error_status_says_its_last_words(tmp_path, monkeypatch):
    bindir = tmp_path / "bin"
    bindir.mkdir()
    mock = bindir / "xfoil"
    mock.write_text(f"#!{sys.executable}\nimport sys\nsys.stdin.read()\n"
                    "print(' XFOIL         Version 6.99')\nprint('Cannot open display')\nsys.exit(1)\n")
    mock.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    run = X.run_xfoil_polar(naca4("0012"), 1e5, [0.0, 2.0])
    assert run.polar is None
    assert "xfoil exited with status 1" in run.error and "'Cannot open display'" in run.error, run.error


def test_golden_forced_transition_goes_into_the_vpar_menu_only_when_set():
    free = X.build_script("f.dat", "p.txt", 6e4, [0.0], 9, 0, 160, 100)
    assert "XTR" not in free
    lines = X.build_script("f.dat", "p.txt", 6e4, [0.0], 9, 0, 160, 100, xtr=(0.1, 0.25)).splitlines()
    i = lines.index("VPAR")
    assert lines[i + 1:i + 4] == ["N 9", "XTR 0.1 0.25", ""]


@needs_xfoil
def test_invariant_forced_transition_caps_the_transition_point():
    free = X.run_xfoil_polar(naca4("0012"), 2e5, [0.0])
    trip = X.run_xfoil_polar(naca4("0012"), 2e5, [0.0], xtr=(0.05, 0.05))
    assert free.polar.data["xtr_top"][0] > 0.3                 # laminar well past 5 % chord when free
    assert trip.polar.data["xtr_top"][0] <= 0.05 + 1e-3 and trip.polar.data["xtr_bot"][0] <= 0.05 + 1e-3
    assert trip.polar.data["cd"][0] > free.polar.data["cd"][0]    # more turbulent skin friction
    assert trip.polar.xtr_forced == (0.05, 0.05)


# ----------------------------------------------------------------- bounds stated before any run

@pytest.mark.parametrize("args, words", [
    (["--ncrit", "1e9"], "option --ncrit: Ncrit 1e+09 is outside 0 < Ncrit <= 20"),
    (["--ncrit", "0"], "option --ncrit: Ncrit 0 is outside 0 < Ncrit <= 20"),
    (["--iter", "3000000000"], "option --iter: 3000000000 iterations is outside 1..10000"),
    (["--iter", "0"], "option --iter: 0 iterations is outside 1..10000"),
    (["--mach", "0.99"], "option --mach: Mach 0.99 is outside 0 <= Mach < 0.9"),
    (["--mach", "-0.1"], "option --mach: Mach -0.1 is outside 0 <= Mach < 0.9"),
    (["--re", "1e30"], "option --re: Reynolds number 1e+30 is outside 1000..1e+08"),
    (["--re", "100"], "option --re: Reynolds number 100 is outside 1000..1e+08"),
    (["--alpha", "0:1:1e-300"], "option --alpha: '0:1:1e-300' gives 1e+300 angles of attack, "
                                "above the cap of 1000 per polar; --max-points N lifts the cap"),
    (["--alpha", "-4:20:0.01"], "gives 2.4e+03 angles of attack, above the cap of 1000 per polar; "
                                "--max-points 2401 lifts the cap"),
    (["--alpha", "0:1:0.1", "--max-points", "5"], "gives 11 angles of attack, above the cap of 5"),
    (["--max-points", "0"], "option --max-points: 0 must be at least 1"),
])
def test_robust_polar_option_bounds_are_one_line_before_any_xfoil_runs(tmp_path, monkeypatch, args, words):
    from inproc import invoke

    from airfoil_tool.polars import backends

    def never(*a, **kw):
        raise AssertionError("a polar was computed")

    monkeypatch.setattr(backends, "compute_polars", never)
    monkeypatch.setattr(X, "run_xfoil_batch", never)
    base = {"--re": "60000", "--alpha": "0:4:1"}
    for i in range(0, len(args), 2):
        base[args[i]] = args[i + 1]
    r = invoke("polar", "sd7037", *[t for kv in base.items() for t in kv], "-o", tmp_path / "pol")
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(err) == 1, r.stderr
    assert words in err[0] and len(err[0]) < 200 and "xfoil produced no result" not in err[0]
    assert not (tmp_path / "pol").exists()


def test_golden_max_points_lifts_the_cap_to_exactly_the_grid(tmp_path, monkeypatch):
    from inproc import invoke

    from airfoil_tool.polars import store

    seen = {}

    def capture(foils, res, settings, out, **kw):
        seen["alphas"] = settings.alphas_deg
        return []

    monkeypatch.setattr(store, "write_polars", capture)
    r = invoke("polar", "sd7037", "--re", "60000", "--alpha", "-4:20:0.01", "--max-points", "2401",
               "-o", tmp_path / "pol")
    assert r.returncode == 0, r.stderr
    a = seen["alphas"]
    assert len(a) == 2401 and a[0] == -4.0 and a[-1] == 20.0 and a[1] == -3.99


# ----------------------------------------------------------------- interrupts and leftovers

_SLEEPER = r'''#!{python}
# A stand-in for xfoil that never finishes: notes its pid, then waits.
import os, sys, time
sys.stdin.read()
open(os.path.join("{piddir}", str(os.getpid())), "w").close()
sys.stdout.write(" XFOIL         Version 6.99\n"); sys.stdout.flush()
time.sleep(120)
'''


@pytest.fixture
def sleeper_xfoil(tmp_path, monkeypatch):
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    bindir, piddir, tmp = tmp_path / "bin", tmp_path / "pids", tmp_path / "tmp"
    for d in (bindir, piddir, tmp):
        d.mkdir()
    mock = bindir / "xfoil"
    mock.write_text(_SLEEPER.format(python=sys.executable, piddir=piddir))
    mock.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    return piddir, tmp


@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
@pytest.mark.slow
def test_robust_interrupted_batch_kills_xfoil_at_once_and_removes_its_folders(sleeper_xfoil, signum):
    import signal
    import threading
    import time

    piddir, tmp = sleeper_xfoil
    jobs = [X.PolarJob(naca4("0012"), 1e5, (0.0, 1.0), tag=i) for i in range(3)]

    def send_when_running():
        t0 = time.monotonic()
        while len(list(piddir.iterdir())) < 2 and time.monotonic() - t0 < 20:
            time.sleep(0.05)
        signal.pthread_kill(threading.main_thread().ident, getattr(signal, signum))

    threading.Thread(target=send_when_running, daemon=True).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        X.run_xfoil_batch(jobs, workers=2, point_timeout_s=60, timeout_s=60)
    assert time.monotonic() - t0 < 20
    pids = [int(p.name) for p in piddir.iterdir()]
    assert len(pids) == 2                                # the third never started
    time.sleep(0.2)
    assert not [p for p in pids if alive(p)]
    assert list(tmp.iterdir()) == []                     # run folders removed
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL    # handler given back


def test_robust_stale_run_folders_of_gone_processes_are_removed_when_old(tmp_path):
    import time

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    old = time.time() - 2 * X.STALE_AFTER_S

    def run_dir(name: str, pid, age: float | None = old) -> Path:
        d = tmp_path / name
        d.mkdir()
        if pid is not None:
            (d / X.OWNER_MARKER).write_text(f"{pid}\n")
        (d / "p.txt").write_text("x")
        if age is not None:
            for p in (d / X.OWNER_MARKER, d / "p.txt", d):
                if p.exists():
                    os.utime(p, (age, age))
        return d

    stale = run_dir("afxstale", gone.pid)
    young = run_dir("afxyoung", gone.pid, age=None)
    mine = run_dir("afxmine", os.getpid())
    foreign = run_dir("afxforeign", None)
    garbled = run_dir("afxgarbled", "not a pid")
    other_name = run_dir("design-scratch", gone.pid)
    removed = X.clean_stale_run_dirs(tmp_path)
    assert removed == [stale] and not stale.exists()
    assert all(d.exists() for d in (young, mine, foreign, garbled, other_name))


def test_invariant_every_run_folder_is_marked_with_its_process(sleeper_xfoil):
    piddir, tmp = sleeper_xfoil
    d = X._make_run_dir()
    assert d.parent == tmp and d.name.startswith(X.RUN_DIR_PREFIX)
    assert (d / X.OWNER_MARKER).read_text().strip() == str(os.getpid())
    assert X.clean_stale_run_dirs(tmp, stale_after_s=0) == []        # its process runs
    shutil.rmtree(d)


def _start_polar(tmp_path: Path):
    """``airfoil polar`` of two foils on a fine grid (2 workers), once both XFOILs run."""
    import time

    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir(exist_ok=True)
    env = dict(os.environ, TMPDIR=str(tmpdir), PYTHONPATH=str(REPO))
    p = subprocess.Popen([sys.executable, "-m", "airfoil_tool", "polar", "sd7037", "s1223",
                          "--re", "30k,60k,90k", "--alpha", "-4:20:0.25", "--workers", "2",
                          "-o", tmp_path / "out", "--polar-store", tmp_path / "store"],
                         cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60:
        kids = children(p.pid)
        if sum(n == "xfoil" for _, n in kids) >= 2 and any(n == "Xvfb" for _, n in kids):
            return p, kids, tmpdir
        time.sleep(0.05)
    p.kill()
    pytest.fail("airfoil polar did not start two XFOILs")


@pytest.mark.slow
@needs_xfoil
@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
def test_e2e_signal_stops_polar_its_xfoils_xvfb_and_temp_folders(tmp_path, signum):
    import signal
    import time

    p, kids, tmpdir = _start_polar(tmp_path)
    assert len(list(tmpdir.iterdir())) >= 2
    t0 = time.monotonic()
    p.send_signal(getattr(signal, signum))
    out, err = p.communicate(timeout=30)
    assert p.returncode == 130 and time.monotonic() - t0 < 5
    assert err.strip().splitlines()[-1] == "airfoil: interrupted"
    time.sleep(0.3)
    assert [k for k in kids if alive(k[0])] == []
    assert list(tmpdir.iterdir()) == []


@pytest.mark.slow
@needs_xfoil
def test_e2e_sigkill_takes_xfoil_and_xvfb_along_and_the_next_run_cleans_up(tmp_path):
    import signal
    import time

    p, kids, tmpdir = _start_polar(tmp_path)
    p.send_signal(signal.SIGKILL)
    p.wait(30)
    t0 = time.monotonic()
    while [k for k in kids if alive(k[0])] and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert [k for k in kids if alive(k[0])] == []        # PR_SET_PDEATHSIG took them along
    left = list(tmpdir.iterdir())
    assert left and all((d / X.OWNER_MARKER).read_text().strip() == str(p.pid) for d in left)
    old = time.time() - 2 * X.STALE_AFTER_S                # as if minutes had passed
    for d in left:
        for f in [*d.iterdir(), d]:
            os.utime(f, (old, old))
    env = dict(os.environ, TMPDIR=str(tmpdir), PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-m", "airfoil_tool", "polar", "sd7037", "--re", "60000",
                        "--alpha", "0", "-o", tmp_path / "out2", "--polar-store", tmp_path / "store"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert list(tmpdir.iterdir()) == []


# ----------------------------------------------------------------- the automatic second pass

_FLAKY = r'''#!{python}
# A stand-in for xfoil: alphas in FAIL never converge; after 2 failures in a row every further
# point of this process fails (diverged boundary layers) until INIT. Each ALFA it solves is
# appended to the log file, so the test sees exactly what was asked.
import sys, time
FAIL = {fail}
lines = sys.stdin.read().splitlines()
pacc = lines[lines.index("PACC") + 1]
out = sys.stdout
out.write(" XFOIL         Version 6.99\n.OPERva   c>  \n"); out.flush()
rows, bad, left = [], 0, sum(ln.startswith("ALFA ") for ln in lines)
for ln in lines:
    if ln == "INIT":
        bad = 0
    if not ln.startswith("ALFA "):
        continue
    a = float(ln.split()[1])
    left -= 1
    with open("{log}", "a") as f:
        f.write(f"{{a:g}}\n")
    if a in FAIL or bad >= 2:
        bad += 1
        out.write(" VISCAL:  Convergence failed\n")
    else:
        bad = 0
        rows.append(a)
        with open(pacc, "w") as f:
            f.write("  ------ -------- --------- --------- -------- -------- --------\n")
            for r in rows:
                f.write(f"  {{r:6.3f}}  {{0.1 * r:7.4f}}   0.01000   0.00500  -0.0100   0.5000   0.6000\n")
    out.write(".OPERva   c>    Minimum Inviscid Cp = -1.0000   at x =  0.1000\n")
    out.write(f"  Minimum Viscous  Cp = {{-1 - a / 10:7.4f}}   at x =  0.0100\n")
    out.flush()
    if bad == 2 and left:
        time.sleep(1.0)          # a fresh start kills it here, before the next ALFA
'''


@pytest.fixture
def flaky_xfoil(tmp_path, monkeypatch):
    """Install the fake XFOIL with a given never-converging set; returns (install, read_log)."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    bindir, log = tmp_path / "bin", tmp_path / "alfa.log"
    bindir.mkdir()
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")

    def install(fail: set[float]) -> None:
        mock = bindir / "xfoil"
        mock.write_text(_FLAKY.format(python=sys.executable, fail=sorted(fail), log=log))
        mock.chmod(0o755)

    return install, lambda: [float(x) for x in log.read_text().split()]


@pytest.mark.slow
def test_robust_retry_rounds_ask_only_for_lost_alphas_and_stop_after_a_round_that_gains_nothing(
        flaky_xfoil):
    install, alfa_log = flaky_xfoil
    install({3.0, 4.0, 8.0})
    run = X.run_xfoil_polar(naca4("0012"), 1e5, range(10))
    plain = list(map(float, range(10)))            # 3, 4 fail, then 5..9 are spoiled
    round1 = [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]   # fresh XFOIL after 3, 4: 5-7 and 9 converge
    # round 2 would solve 3 cold and 4 after it (both tried in round 1), then 8 cold: only 8 is new
    round2 = [8.0]
    assert alfa_log() == plain + round1 + round2   # and no third round after one that gained 0
    assert list(run.polar.data["alpha_deg"]) == [0.0, 1.0, 2.0, 5.0, 6.0, 7.0, 9.0]
    assert run.polar.n_failed == 3 and run.n_attempted == 10
    assert run.info == {"restarts": 0, "hangs": 0, "fresh_starts": 1, "passes": 3,
                        "retried": 8, "recovered": 4}
    assert run.polar.data["cl"].tolist() == pytest.approx([0.0, 0.1, 0.2, 0.5, 0.6, 0.7, 0.9])


@pytest.mark.slow
def test_robust_retry_round_that_would_repeat_a_tried_history_is_not_run(flaky_xfoil):
    install, alfa_log = flaky_xfoil
    install({3.0, 4.0})
    run = X.run_xfoil_polar(naca4("0012"), 1e5, range(10))
    # round 1 recovers 5..9; round 2 would solve 3 cold then 4 after it, both tried in round 1
    assert alfa_log() == list(map(float, range(10))) + [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    assert run.polar.n_failed == 2 and run.info["passes"] == 2 and run.info["recovered"] == 5


def test_invariant_a_retry_plan_leaves_out_only_points_whose_history_was_tried():
    INIT, tried = X.INIT, {(3.0,): False, (3.0, 4.0): False, (5.0,): True, (5.0, 6.0): False,
                           (-1.0,): False, (-1.0, -2.0): True}
    # 3, 4 fail from a cold start: a fresh XFOIL goes on with 8, cold either way; 8 is new
    assert X._unknown_part([3.0, 4.0, 8.0], 2, tried) == [8.0]
    # without fresh starts (k = 0) what follows 3, 4 depends on them: nothing can be left out
    assert X._unknown_part([3.0, 4.0, 8.0], 0, tried) == [3.0, 4.0, 8.0]
    # a point never tried keeps the rest of its block, even points tried after it
    assert X._unknown_part([5.0, 7.0, 3.0, 4.0], 2, tried) == [5.0, 7.0, 3.0, 4.0]
    # 5 converges, so 6 (tried after 5) is no fresh start: 6, 9 stay
    assert X._unknown_part([5.0, 6.0, 9.0], 2, tried) == [5.0, 6.0, 9.0]
    # a block tried throughout goes whole, with its INIT; the next block starts the plan
    assert X._unknown_part([5.0, INIT, -1.0, -2.0], 2, tried) == []
    assert X._unknown_part([3.0, 4.0, INIT, -1.0, -3.0], 2, tried) == [-1.0, -3.0]
    assert X._unknown_part([8.0, INIT, 3.0, 4.0, 2.0], 2, tried) == [8.0, INIT, 2.0]


def test_robust_few_lost_points_get_no_second_pass(flaky_xfoil):
    install, alfa_log = flaky_xfoil
    install({4.0, 7.0})                             # 2 of 10 lost: at most max(2, 10 %)
    run = X.run_xfoil_polar(naca4("0012"), 1e5, range(10))
    assert alfa_log() == list(map(float, range(10)))
    assert run.polar.n_failed == 2 and "passes" not in run.info


def test_golden_retry_plan_goes_up_from_the_pivot_then_down_after_init():
    grid = [-2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
    assert X.retry_plan([3.0, -2.0, 1.0, -1.0], grid) == [1.0, 3.0, X.INIT, -1.0, -2.0]
    assert X.retry_plan([-1.0], grid) == [-1.0]
    assert X.retry_plan([2.0, 0.0], grid) == [0.0, 2.0]
    assert X.build_script("f.dat", "p.txt", 6e4, [X.INIT, 1.0, X.INIT, 2.0], 9, 0, 160, 100) \
        .splitlines().count("INIT") == 1            # never before the first ALFA of a fresh XFOIL


def _raw_xfoil(xs, foil, re: float, plan: list) -> dict[float, tuple[float, float]]:
    """alpha -> (CL, CD) from one direct XFOIL run of ``plan`` (no sweep, no retry, no merge)."""
    import tempfile

    name, xy = X.analysis_coordinates(foil)
    with tempfile.TemporaryDirectory() as d:
        X._write_dat(Path(d) / "f.dat", name, xy)
        script = X.build_script("f.dat", "p.txt", re, plan, 9, 0, 160, 100)
        subprocess.run([X.find_xfoil()], input=script.encode(), cwd=d, env=xs.env(),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
        p = Path(d) / "p.txt"
        rows = X.parse_pacc(p.read_text()) if p.exists() else np.zeros((0, 7))
    return {float(r[0]): (float(r[1]), float(r[2])) for r in rows}


@pytest.fixture(scope="module")
def s1223_passes():
    """S1223 polars (-4..20 step 0.5, Re 60k, where a plain sweep loses points): the plain sweep, the
    default run (retry rounds of the lost alphas) and the whole sweep run with fresh restarts (the
    former second pass)."""
    from airfoil_tool.geometry import load_foil

    if not xfoil_available():
        pytest.skip("xfoil or Xvfb is not installed")
    foil = load_foil("s1223")
    alphas = np.round(np.arange(-4, 20.001, 0.5), 3)
    out = {}
    with X.XServer() as xs:
        for re in (6e4,):
            out[re] = {"plain": X.run_xfoil_polar(foil, re, alphas, xserver=xs, restart_after_failures=0),
                       "merged": X.run_xfoil_polar(foil, re, alphas, xserver=xs),
                       "whole": X.run_xfoil_polar(foil, re, alphas, xserver=xs,
                                                  restart_after_failures=X.RESTART_AFTER_FAILURES)}
    return foil, out


@pytest.mark.slow
@needs_xfoil
def test_invariant_retry_rounds_keep_the_plain_sweep_and_at_least_the_whole_sweep_rerun(s1223_passes):
    _, out = s1223_passes
    plain, merged, whole = out[6e4]["plain"], out[6e4]["merged"], out[6e4]["whole"]
    assert merged.info["passes"] >= 2
    assert merged.n_converged >= whole.n_converged            # the former second pass kept the better
    assert merged.n_converged == plain.n_converged + merged.info["recovered"]
    assert merged.polar.n_failed == 49 - merged.n_converged
    if plain.polar is not None:                                # every plain-sweep point kept as it was
        m = merged.polar.data.to_frame().set_index("alpha_deg")
        p = plain.polar.data.to_frame().set_index("alpha_deg")
        assert set(p.index) <= set(m.index)
        assert np.array_equal(m.loc[p.index, ["cl", "cd", "cm"]].to_numpy(), p[["cl", "cd", "cm"]].to_numpy())


@pytest.mark.slow
@needs_xfoil
def test_invariant_every_retried_point_is_what_xfoil_gives_for_that_alpha_solved_from_a_cold_start(
        s1223_passes):
    """Each point a retry round added (S1223, Re 60k) equals a direct XFOIL run that solves that
    alpha alone (cold start), or, where that does not converge, the lost alpha the round solved
    before it and then this one."""
    foil, out = s1223_passes
    plain, merged = out[6e4]["plain"], out[6e4]["merged"]
    got = merged.polar.data.to_frame().set_index("alpha_deg")
    first = set(plain.polar.data["alpha_deg"])
    retried = [a for a in got.index if a not in first]
    lost = sorted(a for a in np.round(np.arange(-4, 20.001, 0.5), 3) if a not in first)
    assert retried
    with X.XServer() as xs:
        for a in retried:
            ref = _raw_xfoil(xs, foil, 6e4, [a])
            if a not in ref:
                i = lost.index(a)
                before = lost[i - 1] if a > 0 else lost[i + 1]
                ref = _raw_xfoil(xs, foil, 6e4, [before, a])
            assert a in ref, a
            assert got.cl[a] == pytest.approx(ref[a][0], abs=2e-4), a
            assert got.cd[a] == pytest.approx(ref[a][1], rel=1e-3), a
