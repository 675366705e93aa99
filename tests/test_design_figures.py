"""The design's figures read: one colour per foil everywhere, chord labels that never overlap, the
transition band and the twist-limited stations named, gaps never bridged, Cp,min axes inverted,
a render that is right for any face order, the simulation runs on shared axes.

Figures are inspected as matplotlib objects: ``save_figure`` is replaced by one that draws the
figure and keeps it.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.columns import Columns
from airfoil_tool.plots import palette


@pytest.fixture
def kept(monkeypatch):
    """Keep every figure the plots module under test saves (drawn, not written)."""
    figs = []

    def save(fig, path, force=False, dpi=150):
        fig.canvas.draw()
        figs.append(fig)
        return path

    monkeypatch.setattr("airfoil_tool.plots.figures.save_figure", save)
    return figs


# ------------------------------------------------------------------------------ palette

def test_invariant_one_colour_per_foil_by_the_foil_id_rule():
    assert palette.foil_color("Franky-2") == palette.foil_color("franky_2") == palette.foil_color("FRANKY 2")
    assert palette.foil_color("franky") != palette.foil_color("franky-2")
    paper = ["ag14", "rg14", "rg15", "s1223", "sd7032", "sd7037", "sd7062", "naca4412", "franky", "franky-2"]
    assert len({palette.foil_color(f) for f in paper}) == len(paper)


def test_invariant_an_unknown_foil_keeps_its_colour_and_a_near_name_is_not_a_known_foil():
    assert palette.foil_color("franky-40") == palette.foil_color("Franky 40")
    assert palette.foil_color("franky-40") in palette.OTHER_COLORS
    assert palette.foil_color("naca4412-modified") != palette.foil_color("naca4412")


# ---------------------------------------------------------------------- planform drawing

def _planform(n: int, limited=()):
    from airfoil_tool.rotor import ChordLaw

    law = ChordLaw.default()
    r = np.linspace(0.40, 0.65, n)
    c = np.interp(r, law.r_m, law.chord_m)
    foils = ["ag14"] * (n // 5) + ["franky"] * (n // 2 - n // 5) + ["franky-2"] * (n - n // 2)
    lim = np.zeros(n, bool)
    lim[list(limited)] = True
    alpha = np.full(n, 10.0)
    built = np.where(lim, 3.0, alpha)
    phi = np.full(n, 25.0)
    t = Columns({"r_m": r, "chord_m": c, "foil": foils, "alpha_deg": alpha, "phi_deg": phi,
                 "pitch_deg": alpha + phi, "alpha_built_deg": built, "twist_limited": lim})
    return SimpleNamespace(table=t, totals={"n_wings": 4, "thrust_N": 4.6, "power_W": 14.0,
                                            "as_built": {"thrust_N": 4.3}},
                           inputs={"r_root_m": 0.40, "r_tip_m": 0.65, "omega_rad_s": 7.6, "n_wings": 4,
                                   "chord_law": {"r_m": list(law.r_m), "chord_m": list(law.chord_m)}})


def _overlaps(texts) -> int:
    boxes = [t.get_window_extent() for t in texts]
    return sum(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


@pytest.mark.parametrize("n", [6, 30, 61])
@pytest.mark.slow
def test_invariant_planform_chord_labels_never_overlap_and_ends_are_labelled(kept, tmp_path, n):
    from airfoil_tool.plots.planform import plot_planform

    pf = _planform(n)
    plot_planform(pf, tmp_path / "w.png")
    ax = kept[0].axes[0]
    chords = {f"{x:.0f}" for x in pf.table["chord_m"] * 1000}
    labels = [t for t in ax.texts if t.get_text() in chords]
    assert 2 <= len(labels) <= (n if n <= 9 else 9)
    assert _overlaps(labels) == 0
    xs = sorted(t.get_position()[0] for t in labels)
    assert xs[0] == pytest.approx(400.0) and xs[-1] == pytest.approx(650.0)
    if n == 6:
        assert len(labels) == 6          # few stations: every chord is labelled


@pytest.mark.slow
def test_invariant_planform_names_each_foil_once_and_the_transition_band_in_the_legend(kept, tmp_path):
    from airfoil_tool.plots.planform import plot_planform

    plot_planform(_planform(30), tmp_path / "w.png")
    legend = [t.get_text() for t in kept[0].axes[0].get_legend().get_texts()]
    assert [x.split(" (")[0] for x in legend[:3]] == ["ag14", "franky", "franky-2"]
    assert any(x.startswith("transition region 400-450") for x in legend)
    # no foil name is drawn inside the planform (they ran together at 30 stations)
    assert not [t for t in kept[0].axes[0].texts if t.get_text() in ("ag14", "franky", "franky-2")]


@pytest.mark.slow
def test_invariant_pitch_panel_says_twist_limited_stations_hold_pitch_and_shows_as_built_alpha(kept, tmp_path):
    from airfoil_tool.plots.planform import plot_planform

    plot_planform(_planform(12, limited=(0, 11)), tmp_path / "w.png")
    ax2 = kept[0].axes[1]
    labels = [t.get_text() for t in ax2.get_legend().get_texts()]
    assert any("held where twist-limited" in x for x in labels)
    assert any(x.startswith("twist-limited (2 stations)") for x in labels)
    built = next(ln for ln in ax2.get_lines() if ln.get_label().startswith("alpha as built"))
    assert list(built.get_ydata()) == [3.0] + [10.0] * 10 + [3.0]


def test_golden_label_stations_keeps_the_gap_and_the_priority():
    from airfoil_tool.plots.planform import label_stations

    r = np.arange(0.0, 101.0, 10.0)                 # 11 stations, 10 mm apart
    assert label_stations(r, [0, 10, 5, 1, 2, 3, 8], min_gap_mm=25.0) == [0, 5, 10]
    assert label_stations(r, [0, 10, 5, 1, 2, 3, 8], min_gap_mm=20.0) == [0, 2, 5, 8, 10]
    assert label_stations(r, list(range(11)), min_gap_mm=0.0, max_labels=4) == [0, 1, 2, 3]


# ------------------------------------------------------------------------------- polars

@pytest.mark.slow
def test_invariant_polar_figure_breaks_gaps_inverts_cp_and_uses_the_palette(kept, tmp_path, monkeypatch):
    from airfoil_tool.plots import polars as P

    # a polar with a gap between 4 and 8 deg (non-converged points)
    a = np.array([0.0, 1, 2, 3, 4, 8, 9, 10])
    data = pd.DataFrame({"alpha_deg": a, "cl": 0.1 * a, "cd": 0.01 + 0 * a, "cpmin": -0.2 * a - 0.5})
    pol = SimpleNamespace(data=data, re=60000.0, values=lambda k: (data["cl"] / data["cd"]).to_numpy())
    ps = SimpleNamespace(foils=["franky"], resolve=lambda f, **k: f, polars_for=lambda n: [pol],
                         at_re=lambda n, re: pol)
    saved = []
    monkeypatch.setattr(P, "atomic_path", _FakeAtomic(saved))
    P.plot_polars(ps, 60000.0, tmp_path / "p.png", marks={"franky": 9.0})
    fig = saved[0]
    a_cl, a_pol, a_ratio, a_cp = fig.axes
    assert a_cp.yaxis_inverted() and not a_cl.yaxis_inverted()
    line = next(ln for ln in a_cl.get_lines() if ln.get_label().startswith("franky"))
    x = np.asarray(line.get_xdata(), float)
    assert np.isnan(x).sum() == 1 and np.nanargmax(np.isnan(x)) == 5      # one break, between 4 and 8 deg
    assert line.get_color() == palette.foil_color("franky")
    star = [ln for ln in a_cl.get_lines() if ln.get_marker() == "*"]
    assert star and list(star[0].get_xdata()) == [9.0]


class _FakeAtomic:
    """Stands in for atomic_path: keeps the figure being saved instead of writing it."""

    def __init__(self, saved):
        self.saved = saved

    def __call__(self, path, force=False):
        import contextlib

        saved = self.saved

        @contextlib.contextmanager
        def cm():
            import matplotlib.pyplot as plt

            saved.append(plt.gcf())
            yield path

        return cm()


# ------------------------------------------------------------------------------- render

def _quad(z: float, x0: float, color_faces: bool = True):
    """Two triangles of a unit square at height z (normal +z), shifted by x0."""
    v = np.array([[x0, 0, z], [x0 + 1, 0, z], [x0 + 1, 1, z], [x0, 1, z]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    return v, f


def test_invariant_raster_is_right_for_any_face_order():
    from airfoil_tool.plots.planform import shade_raster

    # a near square over a far one, seen from +z; tilt the near one so that it shades darker
    v1, f1 = _quad(0.0, 0.0)
    v2, f2 = _quad(1.0, 0.5)
    v2[:, 2] += 0.3 * v2[:, 0]
    v = np.vstack([v1, v2])
    f = np.vstack([f1, f2 + 4])
    n = np.cross(v[f][:, 1] - v[f][:, 0], v[f][:, 2] - v[f][:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    view = (np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    a, _ = shade_raster(v, f, n, view, width_px=200)
    b, _ = shade_raster(v, f[::-1], n[::-1], view, width_px=200)
    assert np.allclose(a, b, atol=1e-9)
    # where they overlap (x in 0.5..1), the near (tilted) square shows
    far_only, both = a[a.shape[0] // 2, 30], a[a.shape[0] // 2, 90]
    near_only = a[a.shape[0] // 2, 170]
    assert np.allclose(both, near_only, atol=0.02) and not np.allclose(both, far_only, atol=0.02)


def test_golden_raster_covers_the_projected_area_and_drops_back_faces():
    from airfoil_tool.plots.planform import shade_raster

    v, f = _quad(0.0, 0.0)
    n = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    view = (np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    img, (x0, x1, y0, y1) = shade_raster(v, f, n, view, width_px=216)
    px = (x1 - x0) / img.shape[1]
    covered = (img[..., :3] < 0.999).any(axis=2).sum() * px * px
    assert covered == pytest.approx(1.0, rel=0.03)            # the unit square
    back, _ = shade_raster(v, f, -n, view, width_px=216)
    assert (back[..., :3] >= 0.999).all()                      # turned away: nothing drawn


# ------------------------------------------------------------------------------ runs

def _run(label_spin, n=50):
    t = np.linspace(0, 5, n)
    h = Columns({"t_s": t, "yaw_rate_rad_s": label_spin * (1 - np.exp(-t)), "z_m": 1.5 * (1 - np.exp(-t)),
                 "wing_lift_N": 4.0 * (1 - np.exp(-t)), "motor_yaw_torque_Nm": 1.0 + 0 * t,
                 "wing_drag_torque_Nm": 1.0 + 0 * t, "motor_thrust_total_N": 4.0 + 0 * t})
    power = {"thrust_W": 40.0, "yaw_W": 15.0, "total_W": 55.0, "baseline_W": 121.9, "reduction": 1 - 55 / 121.9,
             "wing_W": 9.0}
    return SimpleNamespace(records=h, steady={"yaw_rate_rad_s": label_spin, "altitude_m": 1.5, "wing_lift_N": 4.0,
                                              "power": power})


@pytest.mark.slow
def test_invariant_runs_share_axes_with_one_colour_per_run(kept, tmp_path):
    from airfoil_tool.plots.sim import plot_runs
    from airfoil_tool.sim.vehicle import load_vehicle

    runs = {"design wing, bemt aero": _run(7.6), "paper wing, paper aero": _run(9.4)}
    plot_runs(runs, load_vehicle("paper-sim"), tmp_path / "s.png", design_omega_rad_s=7.6)
    fig = kept[0]
    spin, alt, lift, torque, power, bars = fig.axes
    for ax in (spin, alt, lift, power):
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert sum(lb.startswith("design wing, bemt aero") for lb in labels) == 1
        assert sum(lb.startswith("paper wing, paper aero") for lb in labels) == 1
    colours = {ln.get_label().split(":")[0]: ln.get_color() for ln in spin.get_lines()}
    assert colours["design wing, bemt aero"] == palette.run_color("design wing, bemt aero")
    assert any("design spin rate 7.600 rad/s" == ln.get_label() for ln in spin.get_lines())
    for ax in fig.axes:
        for text in (ax.get_xlabel(), ax.get_ylabel()):
            assert "(" not in text or "[" in text        # units written [unit]



def test_invariant_raster_shows_the_nearest_front_face_at_every_pixel_as_a_brute_force_test_does():
    """Overlapping triangles with vertices of their own (so each is shaded flat by its own normal),
    against the raster by definition: every pixel centre tested against every front face, the
    nearest kept, its Lambert shade 0.28 + 0.72 max(0, n . light) of the base colour."""
    from airfoil_tool.plots.planform import shade_raster

    rng = np.random.default_rng(3)
    k = 24
    v = (rng.uniform(-1.0, 1.0, (k, 1, 3)) + rng.uniform(-0.6, 0.6, (k, 3, 3))).reshape(-1, 3)
    f = np.arange(3 * k).reshape(k, 3)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    d, right, up = view = (np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    base = np.array([0.45, 0.62, 0.86])
    img, (x0, x1, y0, y1) = shade_raster(v, f, n, view, width_px=160, color=base)
    H, W = img.shape[:2]
    s = W / (x1 - x0)
    X, Y = np.meshgrid((np.arange(W) + 0.5) / s + x0, y1 - (np.arange(H) + 0.5) / s)
    best = np.full((H, W), -np.inf)
    owner = np.full((H, W), -1)
    unsure = np.zeros((H, W), bool)          # pixel centres on an edge: either side is right
    for j, tri in enumerate(f):
        if n[j] @ d <= 0:
            continue
        p = v[tri]
        (ax, bx, cx), (ay, by, cy) = p @ right, p @ up
        den = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy)
        l1 = ((by - cy) * (X - cx) + (cx - bx) * (Y - cy)) / den
        l2 = ((cy - ay) * (X - cx) + (ax - cx) * (Y - cy)) / den
        lmin = np.minimum(np.minimum(l1, l2), 1 - l1 - l2)
        z = l1 * (p[0] @ d) + l2 * (p[1] @ d) + (1 - l1 - l2) * (p[2] @ d)
        unsure |= np.abs(lmin) < 1e-6
        inside = (lmin >= 0) & (z > best)
        best[inside], owner[inside] = z[inside], j
    light = d + 0.6 * up - 0.3 * right
    light /= np.linalg.norm(light)
    want = np.ones((H, W, 3))
    hit = owner >= 0
    want[hit] = (0.28 + 0.72 * np.clip(n[owner[hit]] @ light, 0, 1))[:, None] * base
    sure = ~unsure
    assert hit.sum() > 2000 and len(np.unique(owner[hit])) > 8      # many faces, overlapping
    assert np.allclose(img[..., :3][sure], want[sure], atol=1e-9)
    assert np.allclose(img[..., 3], 1.0)
