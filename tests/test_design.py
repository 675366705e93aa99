"""``airfoil design`` in process: check, compute, write.

The compute step runs on a reduced design (6 stations, a 0.1 s simulation, the open chain) so these
tests stay in the fast tier; the whole default design through the real CLI is in test_design_e2e.py.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

from conftest import needs_xfoil

from airfoil_tool import design as D
from airfoil_tool.designcfg import load_design
from airfoil_tool.errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

REPO = Path(__file__).resolve().parents[1]
VEHICLES = REPO / "data" / "vehicles"

SMALL = """
[planform]
match_spin = false
{planform}
[simulate]
vehicle = "{vehicle}"
aero = ["paper"]
duration_s = 0.1
"""


def small_design(tmp_path: Path, vehicle: str = "config-1", planform: str = "", name: str = "d.toml"):
    p = tmp_path / name
    if "n_stations" not in planform:
        planform = "n_stations = 6\n" + planform
    p.write_text(SMALL.format(vehicle=vehicle, planform=planform))
    return load_design(p)


def listing(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def computed(tmp_path_factory):
    """One reduced design on config-1 (2 wings), computed in an empty working folder."""
    import os

    d = tmp_path_factory.mktemp("compute")
    cfg = small_design(d)
    here = os.getcwd()
    os.chdir(d)
    try:
        res = D.compute_design(cfg)
    finally:
        os.chdir(here)
    return d, cfg, res


# ------------------------------------------------------------------------ rotor from vehicle

@pytest.mark.slow
def test_e2e_compute_design_on_config1_designs_two_wings_and_writes_nothing(computed):
    folder, cfg, res = computed
    count = tomllib.loads((VEHICLES / "config-1.toml").read_text())["wings"]["count"]
    assert count == 2 and cfg["planform"]["wings"] is None
    assert res.n_wings == 2
    tot = res.planform.totals
    assert tot["n_wings"] == 2
    assert tot["thrust_N"] == pytest.approx(2 * tot["thrust_N_per_wing"], rel=1e-12)
    assert set(res.sims) == {"design wing, paper aero", "paper wing, paper aero"}
    assert list(folder.iterdir()) == [folder / "d.toml"]     # the compute step wrote no file


def test_golden_planform_uses_the_vehicle_air(tmp_path):
    # a vehicle in thinner air: the station Re must be rho*omega*r*c/mu with the vehicle's rho, mu
    text = (VEHICLES / "config-1.toml").read_text()
    text = text.replace("density_kg_m3 = 1.225", "density_kg_m3 = 1.0")
    text = text.replace("viscosity_Pa_s = 1.81e-5", "viscosity_Pa_s = 1.70e-5")
    assert "density_kg_m3 = 1.0\n" in text and "viscosity_Pa_s = 1.70e-5" in text
    (tmp_path / "thin.toml").write_text(text)
    cfg = small_design(tmp_path, vehicle="thin.toml")
    vehicle = D.design_vehicle(cfg)
    ps = D._polar_set(cfg, D._foils(cfg)[2], None)[0]
    pf = D._build_planform(cfg, ps, vehicle, 9.27, ["sd7037", "franky"], D._score_options(cfg), 2)
    t = pf.table
    expect = 1.0 * 9.27 * t["r_m"] * t["chord_m"] / 1.70e-5
    assert list(t["Re"]) == pytest.approx(list(expect), rel=1e-9)


def test_robust_wing_count_differing_from_the_vehicle_is_refused_naming_both(tmp_path):
    cfg = small_design(tmp_path, planform="wings = 4")
    out = tmp_path / "out"
    with pytest.raises(InputError) as e:
        D.run_design(cfg, out)
    msg = str(e.value)
    assert msg.startswith(f"{cfg.source}: ")
    assert "[planform] wings = 4" in msg and "config-1" in msg and "[wings] count = 2" in msg
    assert "\n" not in msg and not out.exists()


def test_invariant_wing_count_equal_to_the_vehicle_is_accepted(tmp_path):
    assert D._wing_count(small_design(tmp_path, planform="wings = 2"), D.design_vehicle(small_design(tmp_path))) == 2
    paper = load_design(None)
    assert D._wing_count(paper, D.design_vehicle(paper)) == 4     # paper-sim has 4


def test_robust_tip_radius_differing_from_the_vehicle_is_refused(tmp_path):
    cfg = small_design(tmp_path, planform="r_tip_m = 0.60\nchord_r_m = [0.40, 0.45, 0.50, 0.60]")
    with pytest.raises(InputError) as e:
        D.compute_design(cfg)
    assert "[planform] r_tip_m = 0.6 m" in str(e.value) and "[wings] r_tip_m = 0.65 m" in str(e.value)


# ------------------------------------------------------------------- errors name the key

@pytest.mark.parametrize("planform, key", [
    ("chord_r_m = [0.40, 0.45, 0.50, 0.60]", "[planform] chord_r_m, chord_m"),  # tip outside the law
    ("chord_r_m = [0.40, 0.50, 0.45, 0.65]", "[planform] chord_r_m, chord_m"),  # not increasing
    ("chord_m = [0.10, 0.19, 0.285]", "[planform] chord_r_m, chord_m"),         # 4 radii, 3 chords
    ("chord_m = [0.10, -0.19, 0.285, 0.24]", "[planform] chord_r_m, chord_m"),
    ("r_root_m = 0.70\nr_tip_m = 0.65", "[planform] r_tip_m"),
    ("n_stations = 0", "[planform] n_stations"),
])
def test_robust_bad_planform_value_names_design_file_and_key_and_writes_nothing(tmp_path, planform, key):
    cfg = small_design(tmp_path, planform=planform)
    out = tmp_path / "out"
    with pytest.raises(InputError) as e:
        D.run_design(cfg, out)
    msg = str(e.value)
    assert msg.startswith(f"{cfg.source}: {key}: "), msg
    assert "option" not in msg and "--" not in msg and "\n" not in msg
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml"]


@pytest.mark.parametrize("text, key, needle", [
    ("[blend]\nratios = [1.5, 0.2]\n", "[blend] ratios", "outside [0, 1]"),
    ("[blend]\nmethod = \"arc\"\nratios = [0.26, -0.1]\n", "[blend] ratios", "outside [0, 1]"),
    ("[score]\nweights = [0.0, 0.0, 0.0]\n", "[score] weights", "sum to 0"),
    ("[score]\nweights = [0.5, -0.5, 0.0]\n", "[score] weights", "must be >= 0"),
])
def test_robust_values_checked_by_a_stage_name_the_key(tmp_path, text, key, needle):
    p = tmp_path / "d.toml"
    p.write_text(text)
    cfg = load_design(p)
    with pytest.raises(InputError) as e:
        D.run_design(cfg, tmp_path / "out")
    assert str(e.value).startswith(f"{p}: {key}: ") and needle in str(e.value)
    assert not (tmp_path / "out").exists()


def test_robust_unknown_vehicle_names_the_design_key_not_an_option(tmp_path):
    cfg = small_design(tmp_path, vehicle="no-such-vehicle")
    with pytest.raises(InputError) as e:
        D.run_design(cfg, tmp_path / "out")
    assert str(e.value).startswith(f"{cfg.source}: [simulate] vehicle: unknown vehicle 'no-such-vehicle'")
    assert "option" not in str(e.value)


# ------------------------------------------------------------------------ write: all or none

@pytest.mark.slow
def test_invariant_every_planned_output_is_written_and_nothing_else(computed, tmp_path, quick_figures):
    _, cfg, res = computed
    files = D.write_design(res, tmp_path / "out")
    plan = D.design_outputs(cfg, res.computed_polars)
    assert set(files) == set(plan)
    assert sorted(listing(tmp_path / "out")) == sorted(p.as_posix() for p in plan.values())
    assert all(files[k] == tmp_path / "out" / plan[k] for k in plan)


def test_invariant_no_figures_writes_the_same_data_files_and_no_png(computed, tmp_path, quick_figures):
    _, cfg, res = computed
    full = D.write_design(res, tmp_path / "full")
    bare = D.write_design(res, tmp_path / "bare", figures=False)
    assert set(full) - set(bare) == set(D.FIGURE_KEYS) and set(bare) <= set(full)
    a, b = listing(tmp_path / "full"), listing(tmp_path / "bare")
    assert not [k for k in b if k.endswith(".png")]
    for k in b:
        if not k.startswith("report."):
            assert a[k] == b[k], k
    md = b["report.md"].decode()
    assert ".png" not in md and "## " in md and "data:image" not in b["report.html"].decode()


@pytest.mark.parametrize("existing", ["wing.csv", "foils/franky.dat", "sim_compare.png", "report.md"])
def test_robust_design_refuses_any_existing_output_and_writes_nothing(computed, tmp_path, existing):
    _, cfg, res = computed
    out = tmp_path / "out"
    (out / existing).parent.mkdir(parents=True, exist_ok=True)
    (out / existing).write_text("mine")
    (out / "notes.txt").write_text("not an output")
    before = listing(out)
    with pytest.raises(InputError) as e:
        D.write_design(res, out)
    assert existing in str(e.value) and "--force" in str(e.value) and "\n" not in str(e.value)
    assert listing(out) == before


def test_robust_run_design_refuses_an_existing_output_before_computing(tmp_path, monkeypatch):
    cfg = small_design(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "wing.csv").write_text("mine")
    monkeypatch.setattr(D, "compute_design", lambda *a, **k: pytest.fail("computed before refusing"))
    with pytest.raises(InputError, match="wing.csv"):
        D.run_design(cfg, out)
    assert listing(out) == {"wing.csv": b"mine"}


def test_invariant_force_replaces_outputs_and_keeps_other_files(computed, tmp_path, quick_figures):
    _, cfg, res = computed
    out = tmp_path / "out"
    out.mkdir()
    (out / "wing.csv").write_text("old")
    (out / "notes.txt").write_text("mine")
    D.write_design(res, out, force=True)
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "wing.csv").read_text().startswith("r_m,")
    assert not [p for p in out.iterdir() if p.name.startswith(".")]    # no scratch folder left


def test_robust_a_writer_failing_half_way_leaves_nothing_behind(computed, tmp_path, quick_figures, monkeypatch):
    _, cfg, res = computed

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr("airfoil_tool.loft.write_mesh", boom)   # after the foils, tables and figures
    out = tmp_path / "new" / "out"
    with pytest.raises(OSError, match="disk full"):
        D.write_design(res, out)
    assert not (tmp_path / "new").exists()
    # into a folder that holds an older run: with force the old files stay as they were
    old = tmp_path / "old"
    old.mkdir()
    (old / "wing.csv").write_text("old run")
    (old / "report.md").write_text("old report")
    before = listing(old)
    with pytest.raises(OSError, match="disk full"):
        D.write_design(res, old, force=True)
    assert listing(old) == before and [p.name for p in old.iterdir()] != []


def test_robust_a_move_failing_half_way_restores_the_folder(computed, tmp_path, quick_figures, monkeypatch):
    _, cfg, res = computed
    out = tmp_path / "out"
    out.mkdir()
    (out / "wing.csv").write_text("old run")
    before = listing(out)
    real = D.os.replace
    moves = []   # moves out of the scratch folder into place (the atomic writers use os.replace too)

    def flaky(a, b):
        if ".design-" in str(a) and ".design-" not in str(b):
            moves.append(Path(b).name)
            if len(moves) == 12:
                raise OSError("device gone")
        return real(a, b)

    monkeypatch.setattr(D.os, "replace", flaky)
    with pytest.raises(OSError, match="device gone"):
        D.write_design(res, out, force=True)
    assert "wing.csv" in moves[:11]     # the old wing.csv had been replaced when the move failed
    assert listing(out) == before
    assert [p.name for p in out.iterdir()] == ["wing.csv"]


@pytest.mark.slow
def test_robust_a_failing_stage_leaves_nothing_behind(tmp_path, monkeypatch):
    cfg = small_design(tmp_path)

    def fail(*a, **k):
        raise InputError("must be > 0", field="duration_s")

    monkeypatch.setattr("airfoil_tool.sim.run.simulate", fail)
    out = tmp_path / "out"
    with pytest.raises(InputError) as e:
        D.run_design(cfg, out)
    assert str(e.value) == f"{cfg.source}: [simulate] duration_s: must be > 0"
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["d.toml"]


@pytest.mark.parametrize("where", ["scratch folder made", "stale scan"])
@pytest.mark.slow
def test_robust_an_interrupt_before_the_scratch_folder_exists_leaves_no_output_folder(
        tmp_path, monkeypatch, where):
    """An interrupt that lands while the scratch folder is being made (or the output folder scanned
    for stale ones) removes the output folder this call created."""
    import airfoil_tool.fileio as fio

    cfg = small_design(tmp_path)
    real_make = fio.make_owned_dir

    def interrupted(*a, **k):
        if where == "scratch folder made":
            real_make(*a, **k)
        raise KeyboardInterrupt

    monkeypatch.setattr(fio, "make_owned_dir" if where == "scratch folder made" else "clean_stale_owned_dirs",
                        interrupted)
    out = tmp_path / "out" / "deeper"
    with pytest.raises(KeyboardInterrupt):
        D.run_design(cfg, out, figures=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml"]


# --------------------------------------------------------------------------------- polars

@needs_xfoil
def test_e2e_design_at_ncrit_5_computes_ncrit_5_polars(tmp_path, monkeypatch, quick_figures):
    # the bundled polars are Ncrit 9: none may stand in for the Ncrit-5 polars this design asks for
    monkeypatch.setenv("AIRFOIL_POLAR_STORE", str(tmp_path / "store"))
    p = tmp_path / "n5.toml"
    p.write_text("""
[blend]
names = ["franky"]
ratios = [0.26]
[candidates]
foils = ["sd7037", "franky"]
[polars]
re = [60000]
alpha_deg = [0.0, 8.0, 2.0]
ncrit = 5.0
[screen]
keep = 2
always_keep = ["franky"]
[score]
re_start = 60000
re_stop = 60000
[planform]
n_stations = 3
[simulate]
aero = ["paper"]
duration_s = 0.1
""")
    cfg = load_design(p)
    res, files = D.run_design(cfg, tmp_path / "out")
    assert sorted((q.foil, q.origin, q.identity.ncrit) for q in res.polar_provenance) == [
        ("franky", "computed", 5.0), ("sd7037", "computed", 5.0)]
    assert {pol.ncrit for pol in res.polarset.polars} == {5.0}
    names = sorted(f.name for f in (tmp_path / "out" / "polars").rglob("*.txt"))
    assert names == ["franky_T1_Re0.060_M0.00_N5.0.txt", "sd7037_T1_Re0.060_M0.00_N5.0.txt"]
    md = files["report_md"].read_text()
    assert "One polar per (foil, Re) at Ncrit 5," in md and "2 computed in this run" in md


def test_invariant_report_counts_the_bundled_polars_points(computed, tmp_path, quick_figures):
    # the convergence table shows the recorded attempted/converged counts of the bundled polars
    from airfoil_tool.polars.identity import read_record

    _, cfg, res = computed
    md = D.write_design(res, tmp_path / "out")["report_md"].read_text()
    row = next(ln for ln in md.split("## 3. Polars")[1].splitlines() if ln.startswith("| sd7037 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    recs = [read_record(f) for f in sorted((REPO / "data" / "polars" / "sd7037").glob("*.txt"))]
    assert cells[1] == str(len(recs)) and cells[2] == "0" and cells[4] == f"bundled {len(recs)}"
    assert int(cells[5]) == sum(r.converged for r in recs) and int(cells[6]) == sum(r.attempted for r in recs)
    assert cells[7] == f"{100 * sum(r.converged for r in recs) / sum(r.attempted for r in recs):.1f}%"


# --------------------------------------------------------------------------------- report

def test_invariant_report_has_relative_paths_and_speaks_of_the_product(computed, tmp_path, quick_figures):
    _, cfg, res = computed
    out = tmp_path / "out"
    files = D.write_design(res, out)
    md = files["report_md"].read_text()
    html = files["report_html"].read_text()
    assert str(tmp_path) not in md and str(tmp_path) not in html and str(REPO) not in md
    assert "Design file: `d.toml`" in md
    for word in ("issue", "ticket", "expectation"):
        assert word not in md.lower(), word
    assert "2 wings (the vehicle's)" in md
    # figure links are relative to the report and point at files that exist
    import re

    links = re.findall(r"!\[[^]]*\]\(([^)]+)\)", md)
    assert links and all(not Path(x).is_absolute() and (out / x).is_file() for x in links)


def test_golden_report_compares_with_the_paper_numbers(computed, tmp_path, quick_figures):
    from airfoil_tool import paper

    _, cfg, res = computed
    md = D.write_design(res, tmp_path / "out")["report_md"].read_text()
    table = md.split("## 9. This run against the paper")[1]
    ref = res.sims["paper wing, paper aero"].steady
    row = next(ln for ln in table.splitlines() if ln.startswith("| steady spin rate"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[3]) == 9.27
    assert float(cells[4]) == pytest.approx(ref["yaw_rate_rad_s"], abs=5e-4)
    assert cells[5] == f"{100 * (ref['yaw_rate_rad_s'] - 9.27) / 9.27:+.1f}%"
    assert len([ln for ln in table.splitlines() if ln.startswith("| ")]) == len(paper.SIMULATION) + 2


# ------------------------------------------------------------------------------ structure

def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_invariant_design_modules_do_not_import_each_other_in_a_loop_or_the_cli():
    pkg = REPO / "airfoil_tool"
    rep = _imports(pkg / "design_report.py")
    assert "airfoil_tool.design" not in rep
    for mod in ("design.py", "design_report.py", "designcfg.py", "report.py", "paper.py", "jsonio.py"):
        assert not any(m.startswith("airfoil_tool.cli") for m in _imports(pkg / mod)), mod


def test_invariant_paper_numbers_live_only_in_paper_py():
    pkg = REPO / "airfoil_tool"
    for mod in ("design.py", "design_report.py", "designcfg.py"):
        text = (pkg / mod).read_text()
        for number in ("9.27", "5.27", "0.571", "1.473", "52.3", "1.033", "1.043", "6.82"):
            assert number not in text, (mod, number)


def test_golden_paper_numbers_are_the_papers(shared_dir):
    from airfoil_tool import paper

    text = (shared_dir / "seed" / "000_0f2a9a88047fe21a.txt").read_text()
    for r in paper.SIMULATION:
        fraction = r.key in ("wing_lift_fraction", "reduction")
        shown = f"{100 * r.value:.1f}\\%" if fraction else f"{r.value:g}"
        if r.key == "baseline_W":
            shown = "122.0"
        assert shown in text, (r.key, shown)
        assert r.part.split(" (")[0] in text, r.part


# ------------------------------------------------------------------------------------ CLI

def test_robust_cli_design_mismatch_is_one_line_exit_2(tmp_path, capsys):
    from airfoil_tool.cli import main

    cfg = small_design(tmp_path, planform="wings = 4")
    with pytest.raises(SystemExit) as e:
        main(["design", cfg.source, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert e.value.code == 2 and len(err.splitlines()) == 1
    assert err.startswith("airfoil: error: ") and "[planform] wings = 4" in err and "[wings] count = 2" in err
    assert not (tmp_path / "out").exists()


def test_invariant_cli_design_command_is_a_module_level_function():
    from airfoil_tool.cli import design_cmds

    tree = ast.parse(Path(design_cmds.__file__).read_text())
    reg = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "register")
    assert not [n for n in ast.walk(reg) if isinstance(n, ast.FunctionDef) and n is not reg]
    assert callable(design_cmds.design_cmd)


# ------------------------------------------------------------------- the report's story

def test_golden_paper_verdict_is_reproduced_within_the_stated_band():
    from airfoil_tool import paper

    spin = paper.simulation("yaw_rate_rad_s")
    assert spin.within == paper.REPRODUCED_WITHIN == 0.02
    assert spin.verdict(9.436) == "reproduced"          # +1.8 %
    assert spin.verdict(9.27 * 1.021) == "differs"
    assert spin.verdict(7.609) == "differs" and spin.verdict(None) == "not run"
    assert paper.simulation("wing_lift_to_drag").verdict(2.56) == "reproduced"    # "approximately 2.5", 5 %
    assert paper.best_foil(60000).foil == "sd7037" and paper.best_foil(60001).foil == "franky"


def test_invariant_score_section_says_this_runs_winners_where_the_paper_claims_its_own(computed, tmp_path,
                                                                                       quick_figures):
    from airfoil_tool import paper
    from airfoil_tool.ids import foil_key

    _, cfg, res = computed
    md = D.write_design(res, tmp_path / "out")["report_md"].read_text()
    sec = md.split("## 5. J-score per Reynolds number")[1].split("\n## ")[0]
    assert "**This run's winners: " in sec and "SD7037 best up to Re 60k, then Franky" in sec
    rows = [ln for ln in sec.splitlines() if ln.startswith("| ") and not ln.startswith("| Re ")]
    assert len(rows) == len(res.scores)
    for r, row in zip(res.scores, rows):
        cells = [c.strip() for c in row.strip("|").split("|")]
        claimed = paper.best_foil(r.re).foil
        assert cells[1] == r.winner and cells[4] == claimed
        assert cells[5] == ("reproduced" if foil_key(r.winner) == foil_key(claimed) else "differs")
        if cells[5] == "differs":     # why: the claimed foil's own J* at this Re, beside the winner's
            assert cells[6].startswith(f"{claimed} J* ") and f"against {float(r.best['J'][0]):.3f}" in cells[6]


def test_invariant_summary_lists_the_claims_and_the_checks(computed, tmp_path, quick_figures):
    _, cfg, res = computed
    md = D.write_design(res, tmp_path / "out")["report_md"].read_text()
    summary = md.split("## Summary")[1].split("\n## ")[0]
    for claim in ("best J* up to Re 60k / above", "foil on the main span", "spin rate of the designed wing",
                  "power reduction of the designed wing"):
        assert f"| {claim} |" in summary, claim
    assert f"{len(res.failed_checks)} check(s) failed" in summary          # the open chain of the small design
    assert "design point: design_spin" in summary
    checks = md.split("## 8. Design checks")[1]
    assert "| design_spin | FAIL |" in checks and "[checks] spin_tolerance" in checks
    # the report speaks of this run's numbers only: no figure of the simulator's runs is missing
    assert "sim_compare.png" in md


def test_robust_a_scratch_folder_left_by_a_killed_run_is_removed_by_the_next(tmp_path):
    import os
    import time

    from airfoil_tool.design import SCRATCH_PREFIX
    from airfoil_tool.fileio import OWNER_MARKER, STALE_AFTER_S, clean_stale_owned_dirs

    out = tmp_path / "out"
    out.mkdir()
    dead = out / f"{SCRATCH_PREFIX}killed"
    dead.mkdir()
    (dead / OWNER_MARKER).write_text("999999999\n")          # a pid that does not run
    (dead / "report.md").write_text("half")
    alive = out / f"{SCRATCH_PREFIX}running"
    alive.mkdir()
    (alive / OWNER_MARKER).write_text(f"{os.getpid()}\n")
    foreign = out / f"{SCRATCH_PREFIX}noone"                 # no marker: not ours, never touched
    foreign.mkdir()
    old = time.time() - 2 * STALE_AFTER_S
    for d in (dead, alive, foreign):
        for p in (d, *d.iterdir()):
            os.utime(p, (old, old))
    assert clean_stale_owned_dirs(out, SCRATCH_PREFIX) == [dead]
    assert not dead.exists() and alive.exists() and foreign.exists()


def test_robust_a_linked_subfolder_of_the_output_is_refused(tmp_path):
    from airfoil_tool.design import check_outputs, design_outputs
    from airfoil_tool.designcfg import load_design

    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "foils").symlink_to(elsewhere)
    outputs = design_outputs(load_design(None))
    assert any(Path(p).parts[0] == "foils" for p in outputs.values())
    with pytest.raises(InputError, match="link out of the folder"):
        check_outputs(out, outputs)
    assert list(elsewhere.iterdir()) == []


def test_robust_a_new_blend_whose_polars_all_fail_is_named_with_the_solver_reason(tmp_path, monkeypatch):
    from airfoil_tool.errors import SolverError
    from airfoil_tool.polars import backends
    from airfoil_tool.polars.xfoil import PolarRun

    p = tmp_path / "d.toml"
    p.write_text('[blend]\nnames = ["franky-41"]\nratios = [0.41]\n[candidates]\n'
                 'foils = ["sd7037", "franky-41"]\n[polars]\nre = [60000, 90000]\n'
                 + SMALL.format(vehicle="paper-sim", planform="n_stations = 6"))
    cfg = load_design(p)
    asked = []

    def failing(jobs, backend, **kw):
        asked.extend((j.foil.name, j.re) for j in jobs)
        return [PolarRun(j.foil.name, j.re, None, len(j.alphas_deg), 0.1, "no point converged (0/49)",
                         tag=j.tag) for j in jobs]

    monkeypatch.setattr(backends, "check_backend", lambda backend: None)
    monkeypatch.setattr(backends, "compute_polars", failing)
    out = tmp_path / "out"
    with pytest.raises(SolverError) as e:
        D.run_design(cfg, out)
    msg = str(e.value)
    assert sorted(asked) == [("franky-41", 60000.0), ("franky-41", 90000.0)]
    assert msg.startswith(f"{p}: [blend] names: no polar of 'franky-41'")
    assert "Re 60000: no point converged (0/49)" in msg and "unknown foil" not in msg
    assert not out.exists()
    from inproc import invoke

    r = invoke("design", p, "--out", out)      # a polar that failed as a whole: exit 1, one line
    assert r.returncode == 1 and not out.exists(), r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith(f"airfoil: error: {p}: [blend] names: no polar")


OPTIMIZE = """
[optimize]
aero = "paper"
free = ["cant_deg", "pitch_root_deg"]
popsize = 4
maxiter = 1
workers = 1
"""


@pytest.mark.slow
def test_e2e_design_optimize_reports_a_winner_its_files_describe_and_its_flight_confirms(tmp_path):
    import json

    import jsonschema

    from inproc import invoke
    from airfoil_tool.optimize import Evaluator, spec_from_design
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.wingtable import read_wing_table

    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(vehicle="paper-sim", planform="n_stations = 6") + OPTIMIZE)
    r = invoke("design", p, "--out", tmp_path / "out", "--optimize", "--json")
    assert r.returncode in (0, 1), r.stderr
    doc = json.loads(r.stdout)
    schema = json.loads((REPO / "docs" / "schemas" / "design.schema.json").read_text())
    assert list(jsonschema.Draft202012Validator(schema).iter_errors(doc)) == []
    o = doc["optimized"]
    rows = {c["design"]: c for c in o["compare"]}
    assert set(rows) >= {"paper wing", "design wing", "optimized"} and rows["optimized"]["feasible"]
    assert not [f for f in doc["failed_checks"] if f.startswith("optimize")]
    # the winner's 30 s flight (a time-stepped run, not the trim) lands on its trim
    assert o["verification_worst_relative_difference"] < 0.01
    # the written wing table is the winner: trimmed again from the file it gives the same spin and power
    cfg = load_design(p)
    ev = Evaluator(load_vehicle("paper-sim"), load_polar_set(None), spec_from_design(cfg))
    back = ev.evaluate_table(read_wing_table(tmp_path / "out" / "optimized" / "wing.csv"))
    cant = o["best"]["values"]["cant_deg"]
    again = ev.evaluate({**o["best"]["values"], "cant_deg": cant})
    # (the JSON carries the values to its printed precision, so a trim from them agrees to 1e-6)
    assert again.omega_rad_s == pytest.approx(rows["optimized"]["omega_rad_s"], rel=1e-6)
    assert ev.evaluate_table(read_wing_table(tmp_path / "out" / "wing.csv")).omega_rad_s == \
        pytest.approx(rows["design wing"]["omega_rad_s"], rel=1e-6)
    assert back.total_W == pytest.approx(rows["optimized"]["total_W"], rel=0.02)
    # the winner is at least as good as the paper's wing under the same model and checks
    assert rows["optimized"]["reduction"] >= rows["paper wing"]["reduction"] - 1e-9
    md = (tmp_path / "out" / "report.md").read_text()
    assert "## 10. Optimized for the vehicle" in md and "| design wing | yes |" in md
    assert (tmp_path / "out" / "optimized" / "pareto.png").is_file()


@pytest.mark.slow
def test_e2e_a_design_with_fabrication_writes_watertight_pieces_that_cover_its_wing(tmp_path):
    import trimesh

    pytest.importorskip("manifold3d")
    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(vehicle="paper-sim", planform="n_stations = 6")
                 + "[fabrication]\nprint = true\nspar_mm = 3.0\n")
    cfg = load_design(p)
    res, files = D.run_design(cfg, tmp_path / "out", figures=False)
    job = res.print_job
    assert job is not None and len(job.pieces) >= 2
    stls = sorted(k for k in files if k.startswith("print_") and k.endswith("_stl"))
    assert len(stls) == len(job.pieces)
    total = 0.0
    for k in stls:
        m = trimesh.load(files[k])
        assert m.is_watertight
        total += m.volume
    spans = sorted(tuple(pc.r_range_m) for pc in job.pieces)
    assert spans[0][0] == pytest.approx(0.40) and spans[-1][1] == pytest.approx(0.65)
    assert all(a[1] == pytest.approx(b[0]) for a, b in zip(spans, spans[1:]))     # no gap between pieces
    loft_mm3 = res.mesh.volume()          # the design's own loft (mm): the pieces are the same wing,
    assert 0.9 * loft_mm3 < total < 1.1 * loft_mm3     # TE thickened and a spar channel cut
    md = (tmp_path / "out" / "report.md").read_text()
    assert "## Print-ready wing" in md and "3 mm rod" in md and (tmp_path / "out" / "print" / "design.3mf").is_file()


def test_robust_slice_without_prusaslicer_is_an_environment_error_before_any_work(tmp_path, monkeypatch):
    from airfoil_tool.errors import EnvironmentProblem
    from airfoil_tool.fabrication import slicer

    pytest.importorskip("manifold3d")
    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(vehicle="paper-sim", planform="n_stations = 6")
                 + "[fabrication]\nprint = true\nslice = true\n")
    monkeypatch.setattr(slicer, "find_slicer", lambda: None)
    monkeypatch.setattr(D, "_polar_set", lambda *a, **k: pytest.fail("polars gathered before the check"))
    with pytest.raises(EnvironmentProblem) as e:
        D.run_design(load_design(p), tmp_path / "out")
    assert e.value.exit_code == 3 and "[fabrication] slice" in str(e.value) and "prusa-slicer" in str(e.value)
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_e2e_the_report_gives_the_slicers_estimate_for_the_designed_pieces(tmp_path, monkeypatch):
    import tempfile

    from airfoil_tool.fabrication import slicer

    pytest.importorskip("manifold3d")
    seen = {}

    def fake_slice_job(job, stl_paths, workdir, config=None):
        import trimesh

        seen["pieces"] = {n: trimesh.load(pth).is_watertight for n, pth in stl_paths.items()}
        seen["workdir"] = workdir
        return {"pieces": {pc.name: {"print_time": "1 h 00 min", "filament_g": 12.5} for pc in job.pieces},
                "print_time_s": 7380.0, "print_time": "2 h 03 min", "filament_g": 25.0, "filament_cm3": 20.0,
                "support_cm3": 1.0, "support_fraction": 0.05}

    monkeypatch.setattr(slicer, "find_slicer", lambda: "/usr/bin/prusa-slicer")
    monkeypatch.setattr(slicer, "slice_job", fake_slice_job)
    p = tmp_path / "d.toml"
    p.write_text(SMALL.format(vehicle="paper-sim", planform="n_stations = 6")
                 + "[fabrication]\nprint = true\nslice = true\n")
    res, files = D.run_design(load_design(p), tmp_path / "out", figures=False)
    assert seen["pieces"] and all(seen["pieces"].values())        # the slicer got every piece, watertight
    assert not Path(seen["workdir"]).exists() and Path(seen["workdir"]).parent == Path(tempfile.gettempdir())
    md = (tmp_path / "out" / "report.md").read_text()
    assert "2 h 03 min of printing with 25 g of filament (5.0 % of it support)" in md
    assert "| 1 h 00 min | 12.5 |" in md


# ------------------------------------------------------------------ figures drawn while computing

@pytest.mark.slow
def test_invariant_figures_drawn_while_the_wing_is_computed_are_the_bytes_drawn_after_it(tmp_path):
    cfg = small_design(tmp_path)
    res, files = D.run_design(cfg, tmp_path / "early")          # the early figures drawn beside compute
    after = D.write_design(res, tmp_path / "after")             # every figure drawn in write_design
    for k in D.EARLY_FIGURES:
        assert files[k].read_bytes() == after[k].read_bytes(), k
        assert files[k].stat().st_size > 1000
    assert listing(tmp_path / "early").keys() == listing(tmp_path / "after").keys()


def _no_drawing_left(tmp_path):
    import multiprocessing as mp

    return mp.active_children() == [] and not list(tmp_path.glob("airfoil-figures-*"))


@pytest.mark.slow
def test_robust_an_early_figure_that_fails_is_raised_and_leaves_nothing_behind(tmp_path, monkeypatch,
                                                                               quick_figures):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    cfg = small_design(tmp_path)

    def bad(results, path, **k):
        raise InputError("unknown figure format '.pngx'", path=path, field="path")

    monkeypatch.setattr("airfoil_tool.plots.scoring.plot_sweep", bad)
    out = tmp_path / "out"
    with pytest.raises(InputError, match="unknown figure format"):
        D.run_design(cfg, out)
    assert not out.exists() and _no_drawing_left(tmp_path)


@pytest.mark.slow
def test_robust_a_computation_failing_while_figures_are_drawn_stops_them_and_leaves_nothing(
        tmp_path, monkeypatch, quick_figures):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    cfg = small_design(tmp_path)
    started = []
    real = D.DesignFigures.start

    def start(self, scored):
        real(self, scored)
        started.append(self.drawing is not None)

    def fail(*a, **k):
        raise InputError("must be > 0", field="duration_s")

    monkeypatch.setattr(D.DesignFigures, "start", start)
    monkeypatch.setattr("airfoil_tool.sim.run.simulate", fail)
    out = tmp_path / "out"
    with pytest.raises(InputError, match="must be > 0"):
        D.run_design(cfg, out)
    import os

    assert started == [(os.cpu_count() or 1) > 1]    # drawing had started (on 2+ cores) when the simulation failed
    assert not out.exists() and _no_drawing_left(tmp_path)


@pytest.mark.slow
def test_robust_a_figure_folder_left_by_a_killed_design_is_removed_by_the_next(tmp_path, monkeypatch,
                                                                             quick_figures):
    import os
    import subprocess
    import sys
    import tempfile
    import time

    from airfoil_tool.fileio import OWNER_MARKER, STALE_AFTER_S

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    old = time.time() - 2 * STALE_AFTER_S

    def left(name, pid):
        d = tmp / name
        d.mkdir()
        (d / OWNER_MARKER).write_text(f"{pid}\n")
        (d / "score_vs_re.png").write_bytes(b"x")
        for p in (d / OWNER_MARKER, d / "score_vs_re.png", d):
            os.utime(p, (old, old))
        return d

    stale = left(f"{D.FIGURES_PREFIX}killed", gone.pid)
    running = left(f"{D.FIGURES_PREFIX}running", os.getpid())      # a design that still runs
    D.run_design(small_design(tmp_path), tmp_path / "out")
    assert not stale.exists() and running.is_dir()
    assert sorted(p.name for p in tmp.iterdir()) == [running.name]  # this run's own folder is gone too
