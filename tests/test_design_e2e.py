"""End to end: ``airfoil design`` on the bundled data, and its numbers against the individual commands.

The whole default design through the real CLI takes several seconds, so this module is in the
``slow`` tier; tests/test_design.py covers check, compute and write in process.
"""

from __future__ import annotations

import json
import re

import pytest

from conftest import needs_xfoil, run_cli

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("design")
    out = cwd / "paper"
    # a relative --out, as in the README's Quick start
    r = run_cli("design", "--out", "paper", "--json", cwd=cwd, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return out, json.loads(r.stdout)


def test_e2e_design_writes_report_and_every_step_file(design):
    out, doc = design
    for name in ("report.md", "report.html", "wing.csv", "wing.stl", "wing.png", "score.json", "screen.csv",
                 "blend_shapes.png", "foils/franky.dat", "foils/franky-2.dat"):
        assert (out / name).is_file(), name
    html = (out / "report.html").read_text()
    # self-contained: every image is embedded, none is linked
    srcs = re.findall(r"<img[^>]+src='([^']+)'", html)
    assert srcs and all(s.startswith("data:image/") for s in srcs)
    md = (out / "report.md").read_text()
    for title in ("Candidate airfoils", "Blended sections", "Polars", "Screening", "J-score", "Wing planform",
                  "simulation", "Design checks", "against the paper"):
        assert title in md, title
    # the README's main job passes its own checks: the spin-matched wing flies at its design point
    assert doc["failed_checks"] == []
    assert doc["n_wings"] == 4     # paper-sim's [wings] count; the design file leaves it to the vehicle
    assert "Design file: `data/designs/paper.toml`" in md
    m = doc["spin_match"]
    assert m["status"] in ("converged", "cycle") and m["passes"][0]["design_omega_rad_s"] == pytest.approx(9.27)
    kept = m["passes"][m["kept_pass"] - 1]
    assert doc["planform"]["omega_rad_s"] == pytest.approx(kept["design_omega_rad_s"])
    flown = doc["simulations"][doc["flown"]]["steady"]["yaw_rate_rad_s"]
    assert flown == pytest.approx(m["flown_omega_rad_s"], rel=1e-12)     # the report's flight is the kept design's
    assert kept["method"] == "trim" and abs(flown - kept["reached_omega_rad_s"]) <= m["tol_rad_s"]
    checks = {c["name"]: c for c in doc["design_checks"]}
    assert checks["design_spin"]["value"] == pytest.approx(
        (flown - doc["planform"]["omega_rad_s"]) / doc["planform"]["omega_rad_s"], rel=1e-9)
    assert abs(checks["design_spin"]["value"]) <= 0.02 and abs(checks["design_lift"]["value"]) <= 0.05


def test_invariant_design_imports_no_pandas_in_any_of_its_processes(tmp_path):
    # -X importtime lists every module each process imports on stderr; the forked drawing processes
    # inherit the flag and stderr, so the listing covers the whole process tree of the command
    import os
    import subprocess
    import sys

    from conftest import REPO

    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(REPO))
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "airfoil_tool", "design", "--out",
                        str(tmp_path / "d")], cwd=REPO, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert (tmp_path / "d" / "sim_compare.png").is_file() and (tmp_path / "d" / "score_vs_re.png").is_file()
    imported = [line.rsplit("|", 1)[-1].strip() for line in r.stderr.splitlines()
                if line.startswith("import time:")]
    assert "matplotlib.pyplot" in imported        # the drawing processes' imports are in the listing
    assert [m for m in imported if m.split(".")[0] == "pandas"] == []


def test_e2e_design_numbers_match_the_individual_commands(design):
    out, doc = design
    # the planform of the report is what `airfoil planform` prints for the same inputs
    short = ",".join(doc["shortlist"])
    # (paper-sim's bemt flies with swirl, and the design designs with the swirl of what it flies)
    r = run_cli("planform", "--omega", repr(doc["planform"]["omega_rad_s"]), "--n-stations", "30", "--foils", short,
                "--swirl", "--json")
    assert r.returncode == 0, r.stderr
    pf = json.loads(r.stdout)
    for k in ("thrust_N", "drag_torque_Nm", "power_W", "lift_paper_N"):
        assert doc["planform"][k] == pytest.approx(pf["totals"][k], rel=1e-12), k
    # the paper-wing reproduction is what `airfoil simulate` prints
    r = run_cli("simulate", "--vehicle", "paper-sim", "--aero", "paper", "--duration", "30", "--json")
    assert r.returncode == 0, r.stderr
    sim = json.loads(r.stdout)["steady"]
    ours = doc["simulations"]["paper wing, paper aero"]["steady"]
    for k in ("yaw_rate_rad_s", "wing_lift_N", "motor_yaw_torque_Nm"):
        assert ours[k] == pytest.approx(sim[k], rel=1e-9), k
    assert ours["power"]["total_W"] == pytest.approx(sim["power"]["total_W"], rel=1e-9)
    # the winners per Re are what `airfoil score` ranks first on the shortlist
    r = run_cli("score", "--re", "30k:100k:10k", "--foils", short, "--json")
    assert r.returncode == 0, r.stderr
    firsts = [g["results"][0]["foil"] for g in json.loads(r.stdout)["by_re"]]
    assert firsts == [w["foil"] for w in doc["winners"]]


def test_robust_design_refuses_to_overwrite_its_outputs(design):
    out, doc = design
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    r = run_cli("design", "--out", out)
    assert r.returncode == 2 and "--force" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert sorted(doc["files"]) and all(str(out.name) in v for v in doc["files"].values())


@needs_xfoil
def test_e2e_design_computes_only_the_missing_polars(tmp_path):
    # a new blend has no bundled polars: the design computes them (and only them) with XFOIL; the
    # other foils' bundled polars have the design's settings (the default alpha grid) and are reused
    (tmp_path / "d.toml").write_text("""
[blend]
names = ["franky-40"]
ratios = [0.40]
[candidates]
foils = ["sd7037", "franky", "franky-40"]
[polars]
re = [60000, 90000]
[screen]
keep = 3
always_keep = ["franky-40"]
[score]
re_start = 60000
re_stop = 90000
re_step = 30000
[planform]
n_stations = 6
[simulate]
aero = ["paper"]
duration_s = 1.0
""")
    r = run_cli("design", tmp_path / "d.toml", "--out", tmp_path / "out", "--json", "--no-figures", timeout=600)
    assert r.returncode in (0, 1), r.stderr[-3000:]
    doc = json.loads(r.stdout)
    made = sorted(p.name for p in (tmp_path / "out" / "polars").rglob("*") if p.is_file())
    assert made == ["franky-40_T1_Re0.060_M0.00_N9.0.polar.json", "franky-40_T1_Re0.060_M0.00_N9.0.txt",
                    "franky-40_T1_Re0.090_M0.00_N9.0.polar.json", "franky-40_T1_Re0.090_M0.00_N9.0.txt"]
    assert any("computed 2 missing polars" in w for w in doc["warnings"])
    assert "franky-40" in doc["shortlist"]


def test_e2e_open_chain_fails_the_spin_check_and_exits_1(tmp_path):
    # the paper's chain: the wing designed at 9.27 rad/s flies at another spin rate with its built pitch
    # (bemt with swirl: its torque at a given spin is lower, and it settles about 5 % faster)
    r = run_cli("design", "--out", tmp_path / "out", "--no-match-spin", "--json", "--no-figures", timeout=600)
    assert r.returncode == 1, r.stderr[-3000:]
    doc = json.loads(r.stdout)
    assert doc["spin_match"] is None and "design point: design_spin" in doc["failed_checks"]
    spin = next(c for c in doc["design_checks"] if c["name"] == "design_spin")
    assert abs(spin["value"]) > spin["limit"] and "[planform] match_spin = false" in spin["text"]
    assert 0.02 < spin["value"] < 0.10


# ------------------------------------------------------------------- signals

QUICK = """
[planform]
n_stations = 6
match_spin = false
[simulate]
aero = ["paper"]
duration_s = 0.5
"""

NEW_BLEND = """
[blend]
names = ["franky-43"]
ratios = [0.43]
[candidates]
foils = ["sd7037", "franky-43"]
[polars]
re = [30000, 60000, 90000]
alpha_deg = [-4.0, 20.0, 0.1]
workers = 2
""" + QUICK


def _start_design(tmp_path, toml: str, ready):
    """``airfoil design`` as a subprocess with a private TMPDIR, once ``ready(pid, out)`` holds."""
    import os
    import subprocess
    import sys
    import time

    from conftest import REPO

    (tmp_path / "d.toml").write_text(toml)
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir(exist_ok=True)
    env = dict(os.environ, TMPDIR=str(tmpdir), PYTHONPATH=str(REPO),
               AIRFOIL_POLAR_STORE=str(tmp_path / "store"))
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "airfoil_tool", "design", "d.toml", "--out", "out"],
                         cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 300 and p.poll() is None:
        if ready(p.pid, out):
            return p, out, tmpdir
        time.sleep(0.02)
    p.kill()
    pytest.fail(f"design never reached the state to interrupt: {p.communicate()[1][-2000:]}")


def _writing(pid, out):
    """The design is writing files: its scratch folder exists in the output folder, marked as its
    own (the marker is written right after the folder is made)."""
    from airfoil_tool.fileio import OWNER_MARKER

    return out.is_dir() and any(n.name.startswith(".design-") and (n / OWNER_MARKER).is_file()
                                for n in out.iterdir())


def _two_xfoils(pid, out):
    from procs import children

    kids = children(pid)
    return sum(n == "xfoil" for _, n in kids) >= 2 and any(n == "Xvfb" for _, n in kids)


def _descendants(pid):
    from procs import children

    out, todo = [], [pid]
    while todo:
        for kid in children(todo.pop()):
            out.append(kid)
            todo.append(kid[0])
    return out


def _drawing_batches(pid, out):
    """The design's drawing process is drawing: it has a child (a batch) of its own."""
    from procs import children

    return any(children(k) for k, _ in children(pid))


@pytest.mark.slow
@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM", "SIGKILL"])
def test_e2e_a_signal_while_figures_are_drawn_ends_every_drawing_process(tmp_path, signum):
    import signal
    import time

    from procs import alive

    p, out, tmpdir = _start_design(tmp_path, QUICK, _drawing_batches)
    kids = _descendants(p.pid)
    assert len(kids) >= 2                       # the drawing process and at least one batch
    p.send_signal(getattr(signal, signum))
    _, err = p.communicate(timeout=60)
    if signum == "SIGKILL":
        assert p.returncode == -signal.SIGKILL
    else:
        assert p.returncode == 130 and err.strip().splitlines()[-1] == "airfoil: interrupted", err[-2000:]
        assert not out.exists()
    t0 = time.monotonic()
    while [k for k in kids if alive(k[0])] and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert [k for k in kids if alive(k[0])] == []     # the drawing process and its batches went too


@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
def test_e2e_signal_while_design_writes_leaves_no_output_folder(tmp_path, signum):
    import signal

    p, out, tmpdir = _start_design(tmp_path, QUICK, _writing)
    p.send_signal(getattr(signal, signum))
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and err.strip().splitlines()[-1] == "airfoil: interrupted", err[-2000:]
    assert not out.exists()                  # the folder it made is gone, with its scratch files
    assert list(tmpdir.iterdir()) == []


@needs_xfoil
@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
def test_e2e_signal_while_design_computes_polars_stops_xfoil_and_xvfb(tmp_path, signum):
    import signal
    import time

    from procs import alive, children

    p, out, tmpdir = _start_design(tmp_path, NEW_BLEND, _two_xfoils)
    kids = children(p.pid)
    t0 = time.monotonic()
    p.send_signal(getattr(signal, signum))
    _, err = p.communicate(timeout=30)
    assert p.returncode == 130 and time.monotonic() - t0 < 5, err[-2000:]
    assert err.strip().splitlines()[-1] == "airfoil: interrupted"
    time.sleep(0.3)
    assert [k for k in kids if alive(k[0])] == []
    assert list(tmpdir.iterdir()) == [] and not out.exists()


def test_e2e_sigkill_while_design_writes_leaves_a_marked_scratch_the_next_run_removes(tmp_path):
    import os
    import signal
    import time

    from airfoil_tool.fileio import OWNER_MARKER, STALE_AFTER_S

    p, out, _ = _start_design(tmp_path, QUICK, _writing)
    p.send_signal(signal.SIGKILL)
    p.wait(30)
    left = [d for d in out.iterdir() if d.name.startswith(".design-")]
    assert left and all((d / OWNER_MARKER).read_text().strip() == str(p.pid) for d in left)
    old = time.time() - 2 * STALE_AFTER_S                 # as if minutes had passed
    for d in left:
        for f in [*d.rglob("*"), d]:
            os.utime(f, (old, old), follow_symlinks=False)
    r = run_cli("design", tmp_path / "d.toml", "--out", out, "--force", timeout=600)
    assert r.returncode in (0, 1), r.stderr[-2000:]     # the short open chain may fail its checks
    assert not [d for d in out.iterdir() if d.name.startswith(".design-")]
    assert (out / "report.html").is_file()


@needs_xfoil
def test_e2e_sigkill_while_design_computes_polars_takes_xfoil_and_xvfb_along(tmp_path):
    import signal
    import time

    from airfoil_tool.fileio import OWNER_MARKER
    from procs import alive, children

    p, out, tmpdir = _start_design(tmp_path, NEW_BLEND, _two_xfoils)
    kids = children(p.pid)
    p.send_signal(signal.SIGKILL)
    p.wait(30)
    t0 = time.monotonic()
    while [k for k in kids if alive(k[0])] and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert [k for k in kids if alive(k[0])] == []
    left = list(tmpdir.iterdir())          # removed by the next run once stale (test_xfoil)
    assert all((d / OWNER_MARKER).read_text().strip() == str(p.pid) for d in left)
    assert not out.exists()
