"""The design's figures have fixed layouts (margins in inches, :mod:`airfoil_tool.plots.layout`):
every tick label, axis label, title and legend lies inside the figure, and none runs into a
neighbouring panel or another panel's labels; legends hung outside a panel get the room they take,
however many entries they have. The runs figure draws long flights thinned to the drawing budget.

Figures are drawn, not written: ``save_figure`` is replaced by one that keeps the figure.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.columns import Columns
from test_design_figures import _FakeAtomic, _planform, _run


@pytest.fixture
def kept(monkeypatch):
    figs = []

    def save(fig, path, force=False, dpi=150):
        figs.append(fig)
        return path

    monkeypatch.setattr("airfoil_tool.plots.figures.save_figure", save)
    return figs


def _boxes(fig):
    """(owner, parent axes index or None, box) of every piece of text of ``fig`` as drawn: per axes
    its x axis, y axis (tick labels and label) and title; each legend on its own (owned by the axes
    it belongs to); the figure's suptitle and legends."""
    if not hasattr(fig.canvas, "get_renderer"):      # closed by pyplot after saving
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    out = []
    for i, ax in enumerate(fig.axes):
        for axis in (ax.xaxis, ax.yaxis) if ax.axison else ():
            bb = axis.get_tightbbox(r)
            if bb is not None and bb.width > 0:
                out.append((("ax", i), i, bb))
        if ax.get_title():
            out.append((("ax", i), i, ax.title.get_window_extent(r)))
        if ax.get_legend() is not None:
            out.append((("legend", i), i, ax.get_legend().get_window_extent(r)))
    for k, lg in enumerate(fig.legends):
        out.append((("figlegend", k), None, lg.get_window_extent(r)))
    if fig._suptitle is not None and fig._suptitle.get_text():
        out.append((("suptitle", 0), None, fig._suptitle.get_window_extent(r)))
    return out


def _layout_problems(fig) -> list[str]:
    """What is clipped by the figure's edge or runs into a piece of another panel."""
    boxes = _boxes(fig)
    W, H = fig.bbox.width, fig.bbox.height
    tol = 1.0                                        # px
    bad = []
    for owner, _, b in boxes:
        if b.x0 < -tol or b.y0 < -tol or b.x1 > W + tol or b.y1 > H + tol:
            bad.append(f"{owner} clipped: {b.bounds} in {W}x{H}")
    for i, (o1, _, b1) in enumerate(boxes):
        for o2, _, b2 in boxes[i + 1:]:
            if o1 != o2 and b1.overlaps(b2):
                bad.append(f"{o1} overlaps {o2} ({b1.bounds} / {b2.bounds})")
    for owner, parent, b in boxes:
        for j, ax in enumerate(fig.axes):
            if j != parent and b.overlaps(ax.bbox):
                bad.append(f"{owner} runs into panel {j}")
    return bad


@pytest.mark.slow
def test_invariant_runs_figure_fits_its_labels_and_draws_a_long_flight_within_the_budget(kept, tmp_path):
    from airfoil_tool.plots.series import MAX_LINE_POINTS
    from airfoil_tool.plots.sim import plot_runs
    from airfoil_tool.sim.vehicle import load_vehicle

    runs = {"design wing, bemt aero": _run(7.6, n=3001), "design wing, paper aero": _run(8.5, n=3001),
            "paper wing, paper aero": _run(9.4, n=3001)}
    plot_runs(runs, load_vehicle("paper-sim"), tmp_path / "s.png", design_omega_rad_s=7.6)
    fig = kept[0]
    assert _layout_problems(fig) == []
    spin = fig.axes[0]
    line = next(ln for ln in spin.get_lines() if ln.get_label().startswith("paper wing"))
    x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    assert len(x) <= MAX_LINE_POINTS
    assert x[0] == 0.0 and x[-1] == 5.0                       # the whole flight
    assert y.max() == pytest.approx(9.4 * (1 - np.exp(-5.0)))  # its highest point


@pytest.mark.slow
@pytest.mark.parametrize("n_foils", [2, 9])
def test_invariant_polar_figure_fits_its_labels(tmp_path, monkeypatch, n_foils):
    from airfoil_tool.plots import polars as P

    a = np.arange(-6.0, 21.0)
    pols = {}
    for k in range(n_foils):
        cl = 0.11 * (a + k) - 0.002 * a ** 2
        data = pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": 0.012 + 0.0004 * a ** 2 + 0.01 * k,
                             "cpmin": -0.25 * a - 0.4 - 0.1 * k})
        pols[f"foil-{k}"] = SimpleNamespace(data=data, re=60000.0,
                                            values=lambda key, d=data: (d["cl"] / d["cd"]).to_numpy())
    ps = SimpleNamespace(foils=list(pols), resolve=lambda f, **k: f, polars_for=lambda n: [pols[n]],
                         at_re=lambda n, re: pols[n])
    saved = []
    monkeypatch.setattr(P, "atomic_path", _FakeAtomic(saved))
    P.plot_polars(ps, 60000.0, tmp_path / "p.png", marks={f: 8.0 for f in pols},
                  title="Shortlisted foils at Re = 60000 (star: alpha*, Cp,min reward)")
    assert _layout_problems(saved[0]) == []


@pytest.mark.slow
@pytest.mark.parametrize("n_foils", [3, 10])
def test_invariant_score_figure_makes_room_for_its_legend_however_many_foils(kept, tmp_path, monkeypatch,
                                                                           n_foils):
    from airfoil_tool.plots.scoring import plot_sweep

    re = np.arange(30000.0, 100001.0, 10000.0)
    rows = []
    for k in range(n_foils):
        for j, r in enumerate(re):
            rows.append((f"blend-{k}-of-a-long-name", r, 0.5 + 0.03 * k + 0.01 * j, 3.0 + k,
                         1 if k == n_foils - 1 else 2))
    table = Columns.from_rows(rows, ["foil", "re", "J", "alpha_deg", "rank"])
    monkeypatch.setattr("airfoil_tool.scoring.sweep_table", lambda results: table)
    opts = SimpleNamespace(header=lambda: "J = 0.5,0.3,0.2 x (Cl/Cd, Cl, Cp,min); norm=max")
    plot_sweep([SimpleNamespace(options=opts)], tmp_path / "j.png", title="J* vs Re")
    fig = kept[0]
    assert _layout_problems(fig) == []
    # the legend is not squeezed: it ends inside the figure and begins right of the panel
    r = fig.canvas.get_renderer()
    lg = fig.axes[0].get_legend().get_window_extent(r)
    assert lg.x0 >= fig.axes[0].bbox.x1 and lg.x1 <= fig.bbox.width


@pytest.mark.slow
@pytest.mark.parametrize("n", [12, 30])
def test_invariant_planform_figure_makes_room_for_its_legends(kept, tmp_path, n):
    from airfoil_tool.plots.planform import plot_planform

    pf = _planform(n, limited=(0, n - 1))
    plot_planform(pf, tmp_path / "w.png")
    assert _layout_problems(kept[0]) == []


@pytest.mark.slow
@pytest.mark.parametrize("names", [["s1223", "sd7037"], ["s1223", "sd7037", "ag14", "rg14", "rg15", "sd7032",
                                                          "sd7062", "naca4412", "franky", "franky-2"]])
def test_invariant_outlines_figure_makes_room_for_its_legend(kept, tmp_path, names):
    from airfoil_tool.geometry import load_foil
    from airfoil_tool.plots.geometry import plot_outlines

    plot_outlines([load_foil(n) for n in names], tmp_path / "o.png", title="Parents and blends")
    assert _layout_problems(kept[0]) == []


@pytest.mark.slow
def test_invariant_render_keeps_the_root_and_tip_labels_inside_the_figure(kept, tmp_path):
    from airfoil_tool.plots.planform import render_mesh

    # a flat plate from r = 400 to 650 mm, 100 mm chord: seen from the default view its tip is at
    # the right edge of the picture, where a label centred under it would be cut
    ys = np.linspace(400.0, 650.0, 11)
    v = np.array([[x, y, 0.0] for y in ys for x in (-50.0, 50.0)])
    faces = []
    for k in range(len(ys) - 1):
        a, b, c, d = 2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3
        faces += [[a, b, d], [a, d, c]]
    faces = np.array(faces)
    mesh = SimpleNamespace(vertices=v, faces=faces, units="mm",
                           face_normals=lambda: np.tile([0.0, 0.0, 1.0], (len(faces), 1)))
    render_mesh(mesh, tmp_path / "r.png")
    fig = kept[0]
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    texts = [t for t in fig.axes[0].texts if t.get_text().startswith(("root", "tip"))]
    assert len(texts) == 2
    for t in texts:
        b = t.get_window_extent(r)
        assert b.x0 >= 0 and b.x1 <= fig.bbox.width and b.y0 >= 0, t.get_text()
    assert _layout_problems(fig) == []


# ------------------------------------------------------------------------------ ticks

def _axes_with_view(lo, hi, which="y"):
    """An axes 3.5 in wide and 3.2 in tall (230.4 pt: 7 bins at 3 tick label sizes of 10 pt, 11
    at 2) viewing ``lo`` ... ``hi`` on its ``which`` axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    fig.subplots_adjust(left=0.15, right=0.85, bottom=0.1, top=0.9)
    (ax.set_xlim if which == "x" else ax.set_ylim)(lo, hi)
    return fig, ax, (ax.xaxis if which == "x" else ax.yaxis)


@pytest.mark.parametrize("view", [(0.0, 30.0), (0.05, 1.5), (1.5, 0.05), (-3.2, 205.7), (-1.5, 31.5)])
def test_golden_in_view_locator_places_matplotlibs_x_ticks_and_only_those_inside_the_view(view):
    import matplotlib.pyplot as plt
    from matplotlib.ticker import AutoLocator

    from airfoil_tool.plots.layout import in_view_locator

    fig, ax, axis = _axes_with_view(*view, which="x")      # on x both keep 3 label sizes a tick
    axis.set_major_locator(AutoLocator())
    default = np.asarray(axis.get_major_locator()())
    axis.set_major_locator(in_view_locator())
    ours = np.asarray(axis.get_major_locator()())
    plt.close(fig)
    lo, hi = min(view), max(view)
    assert np.array_equal(ours, default[(default >= lo) & (default <= hi)])
    assert ours.min() >= lo and ours.max() <= hi


def test_golden_in_view_locator_keeps_three_label_sizes_between_y_ticks():
    import matplotlib.pyplot as plt
    from matplotlib.ticker import AutoLocator

    from airfoil_tool.plots.layout import in_view_locator

    fig, ax, axis = _axes_with_view(0.05, 1.5)
    # 7 bins: steps of 0.25 from 0 (below the view: left out) to 1.5
    axis.set_major_locator(in_view_locator())
    assert np.allclose(axis.get_major_locator()(), [0.25, 0.5, 0.75, 1.0, 1.25, 1.5])
    # matplotlib's own y axis keeps 2 label sizes: 9 bins (its most), steps of 0.2, from 0 to 1.6
    axis.set_major_locator(AutoLocator())
    assert np.allclose(axis.get_major_locator()(), np.arange(0.0, 1.61, 0.2))
    axis.set_major_locator(in_view_locator(spacing_labels=2.0))
    assert np.allclose(axis.get_major_locator()(), [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4])
    axis.set_major_locator(in_view_locator(nbins=4, min_ticks=2))   # at most 4 bins: steps of 0.5
    assert np.allclose(axis.get_major_locator()(), [0.5, 1.0, 1.5])
    axis.set_major_locator(in_view_locator(nbins=4))            # 3 ticks are too few: 0.25 again
    assert np.allclose(axis.get_major_locator()(), [0.25, 0.5, 0.75, 1.0, 1.25, 1.5])
    plt.close(fig)


def test_invariant_a_short_axis_keeps_four_ticks_inside_its_view():
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.layout import MIN_TICKS, in_view_locator

    # an outline to scale: y/c from -0.065 to 0.18 on an axis 1 in tall (2 bins at 3 label sizes)
    fig, ax = plt.subplots(figsize=(8.0, 1.25))
    fig.subplots_adjust(bottom=0.1, top=0.9)
    ax.set_ylim(-0.065, 0.18)
    ax.yaxis.set_major_locator(in_view_locator())
    ticks = np.asarray(ax.yaxis.get_major_locator()())
    plt.close(fig)
    assert MIN_TICKS == 4 and len(ticks) >= 4
    assert np.allclose(ticks, [-0.05, 0.0, 0.05, 0.1, 0.15])     # steps of 0.05, not 0.1
    assert ticks.min() >= -0.065 and ticks.max() <= 0.18


@pytest.mark.slow
def test_invariant_in_view_ticks_draw_matplotlibs_picture_at_its_spacing_making_no_tick_unseen():
    import matplotlib.pyplot as plt
    from matplotlib.ticker import AutoLocator

    from airfoil_tool.plots.layout import Margins, fixed_subplots, in_view_locator

    def draw(locators):
        fig, axs = fixed_subplots(2, 2, figsize=(8, 6), margins=Margins(0.8, 0.2, 0.6, 0.4, 0.8, 0.6))
        t = np.linspace(0, 30, 200)
        for k, ax in enumerate(axs.flat):
            ax.plot(t, (k + 1) * np.exp(-t / 7) + 0.05, label=f"run {k}")
            ax.grid(alpha=0.3)
            ax.set(xlabel="time [s]", ylabel="value [-]", title=f"Panel {k}")
        axs[1, 1].invert_yaxis()
        if locators is not None:
            for ax in fig.axes:
                ax.xaxis.set_major_locator(locators[0]())
                ax.yaxis.set_major_locator(locators[1]())
        fig.canvas.draw()
        made = sum(len(ax.xaxis.majorTicks) + len(ax.yaxis.majorTicks) for ax in fig.axes)
        pixels = np.asarray(fig.canvas.buffer_rgba()).copy()
        shown = sum(len(axis.get_ticklocs()) for ax in fig.axes for axis in (ax.xaxis, ax.yaxis))
        plt.close(fig)
        return pixels, made, shown

    at_two, made, shown = draw((in_view_locator, lambda: in_view_locator(spacing_labels=2.0)))
    theirs, made_default, shown_default = draw((AutoLocator, AutoLocator))
    assert np.array_equal(at_two, theirs)                      # matplotlib's ticks, no more made
    assert made == shown < made_default
    ours, made, shown = draw(None)                             # as fixed_subplots gives them
    assert made == shown < shown_default


def test_invariant_panels_sharing_a_time_axis_show_one_range_labelled_once():
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.layout import Margins, fixed_subplots, share_time_axes

    fig, (top, mid, bottom) = fixed_subplots(3, 1, figsize=(4, 6), margins=Margins(0.6, 0.2, 0.5, 0.3, 0, 0.5))
    top.plot([0, 12], [0, 1])
    bottom.plot([0, 30], [1, 0])
    share_time_axes(bottom, top, mid)
    fig.canvas.draw()
    assert top.get_xlim() == mid.get_xlim() == bottom.get_xlim()
    assert bottom.get_xlim()[1] >= 30                          # the longest series fits every panel
    shown = [[lb.get_text() for lb in ax.get_xticklabels() if lb.get_visible() and lb.get_text()]
             for ax in (top, mid, bottom)]
    assert shown[0] == shown[1] == [] and len(shown[2]) >= 3
    assert len(top.get_xticks()) == len(bottom.get_xticks())   # ticks and grid stay on every panel
    plt.close(fig)


def test_invariant_in_view_ticks_give_way_to_the_ticks_of_data_with_units():
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.layout import Margins, fixed_subplots

    fig, ax = fixed_subplots(figsize=(4, 3), margins=Margins(0.6, 0.2, 0.5, 0.3))
    ax.bar(["spinning", "baseline", "paper wing"], [55.0, 121.9, 52.3])
    fig.canvas.draw()
    assert [t.get_text() for t in ax.get_xticklabels()] == ["spinning", "baseline", "paper wing"]
    plt.close(fig)
