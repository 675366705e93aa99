"""Fixed figure layouts: margins and gaps given in inches, titles at a fixed height.

``tight_layout`` and ``layout="constrained"`` measure every tick label, title and legend of a
figure before it is drawn, and drawing measures them again; and an axes title whose height is left
to matplotlib measures its axes' tick labels once more to stay clear of them. On a multi-panel
figure these passes of text layout are most of the drawing time. The toolkit's figures have known
sizes and labels of known length, so each is made by :func:`fixed_subplots`: the panel grid placed
by :class:`Margins` (inches around the grid and between its panels, wide enough for the tick
labels, axis labels, titles and legends the figure draws; the figure tests check that nothing is
clipped or overlaps a neighbour) and every title at the top of its axes (none of these figures has
tick labels above an axes, where a title would have to move up).

Ticks are most of what is left (half the drawing of a six-panel figure): an axis makes one tick
(two lines, a grid line and two labels) per location its locator gives, and matplotlib's
``AutoLocator`` gives one more beyond each end of the view, which is made, labelled and never
drawn, and packs a y axis twice as densely as an x axis (a tick every 2 label heights, up to 9
bins, on a panel 2.3 in tall). :func:`fixed_subplots` gives every axis the ticks of
:func:`in_view_locator`: matplotlib's steps, only inside the view, at least 3 label sizes apart on
both axes (:data:`TICK_SPACING_LABELS`, matplotlib's x spacing).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Margins:
    """Space [inch] between the figure edges and the panel grid (``left_in`` ... ``top_in``) and
    between neighbouring columns (``wspace_in``) and rows (``hspace_in``) of panels."""

    left_in: float
    right_in: float
    bottom_in: float
    top_in: float
    wspace_in: float = 0.0
    hspace_in: float = 0.0


def set_margins(fig, m: Margins) -> None:
    """Place the panel grid of ``fig`` (made by ``plt.subplots``) with the margins ``m``.

    ``fig.subplots_adjust`` takes the gaps as fractions of the mean panel width and height; they
    are worked out here from the figure size and the grid's shape. Raises ValueError when the
    margins leave no room for the panels."""
    w_in, h_in = fig.get_size_inches()
    nrows, ncols = fig.axes[0].get_gridspec().get_geometry() if fig.axes else (1, 1)
    panel_w = (w_in - m.left_in - m.right_in - (ncols - 1) * m.wspace_in) / ncols
    panel_h = (h_in - m.top_in - m.bottom_in - (nrows - 1) * m.hspace_in) / nrows
    if panel_w <= 0 or panel_h <= 0:
        raise ValueError(f"margins leave no room for the panels of a {w_in:g} x {h_in:g} in figure")
    fig.subplots_adjust(left=m.left_in / w_in, right=1.0 - m.right_in / w_in, bottom=m.bottom_in / h_in,
                        top=1.0 - m.top_in / h_in, wspace=m.wspace_in / panel_w, hspace=m.hspace_in / panel_h)


#: the least room [tick label heights] from one tick to the next, on either axis: matplotlib keeps
#: 3 on x axes and 2 on y axes, which gives a short y axis (a panel of a grid) 8 or 9 ticks
TICK_SPACING_LABELS = 3.0
#: the fewest ticks inside the view: the spacing gives way (a finer step) on an axis so short that
#: it would show fewer values (an outline drawn to scale: its thickness axis)
MIN_TICKS = 4


def in_view_locator(nbins: int | str = "auto", spacing_labels: float = TICK_SPACING_LABELS,
                    min_ticks: int = MIN_TICKS):
    """A tick locator that places ticks as matplotlib's ``AutoLocator`` does (at most
    ``nbins + 1``, with steps of 1, 2, 2.5 or 5 times a power of ten) and gives only those inside
    the view interval (to the tolerance with which matplotlib draws a tick at an end), so an axis
    makes no tick it does not draw. ``nbins="auto"``: as many bins as the axis length takes at
    ``spacing_labels`` tick label sizes each (at most 9, as matplotlib), worked out each time
    the ticks are placed (the length an axis has when drawn); but a finer step where that would
    leave fewer than ``min_ticks`` ticks inside the view (matplotlib's ``min_n_ticks``)."""
    import matplotlib as mpl
    from matplotlib.font_manager import FontProperties
    from matplotlib.ticker import MaxNLocator

    class InViewLocator(MaxNLocator):
        def __call__(self):
            vmin, vmax = self.axis.get_view_interval()
            if nbins == "auto":
                self.set_params(nbins=self._bins())
            locs = self.tick_values(vmin, vmax)
            lo, hi = min(vmin, vmax), max(vmin, vmax)
            tol = 1e-10 * (hi - lo)                 # matplotlib's _interval_contains_close
            return locs[(locs >= lo - tol) & (locs <= hi + tol)]

        def _bins(self) -> int:
            axis = self.axis
            name = axis.axis_name
            box = axis.axes.bbox
            length_pt = (box.width if name == "x" else box.height) * 72.0 / axis.get_figure(root=True).dpi
            size_pt = FontProperties(size=mpl.rcParams[f"{name}tick.labelsize"]).get_size_in_points()
            return int(np.clip(np.floor(length_pt / (spacing_labels * size_pt)), 1, 9))

    import numpy as np

    return InViewLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10], min_n_ticks=min_ticks)


def use_in_view_ticks(ax) -> None:
    """Give the x and y axes of ``ax`` an :func:`in_view_locator` each, in the place of
    matplotlib's default locator: a later ``set_xscale``, ``set_xticks`` and the like replace it as
    they replace any locator, and so does data with units (dates, categories), as for the
    default."""
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(in_view_locator())
        axis.isDefault_majloc = True


def fixed_subplots(nrows: int = 1, ncols: int = 1, *, margins: Margins, **kwargs):
    """``plt.subplots(nrows, ncols, **kwargs)`` with the panel grid placed by ``margins``
    (:func:`set_margins`), every axes title at a fixed height, just above its axes, and ticks
    only inside the view (:func:`use_in_view_ticks`). Returns ``(fig, axes)`` as
    ``plt.subplots`` does. pyplot must be set up already (the Agg backend)."""
    import matplotlib.pyplot as plt

    with plt.rc_context({"axes.titley": 1.0}):     # axes made here never move their title
        fig, axs = plt.subplots(nrows, ncols, **kwargs)
    set_margins(fig, margins)
    for ax in fig.axes:
        use_in_view_ticks(ax)
    return fig, axs


def share_time_axes(bottom, *above) -> None:
    """Let the axes ``above`` share the x axis of ``bottom`` (the panel under them in one column)
    and leave its tick labels to ``bottom``: they show one range, and each panel keeps its ticks
    and grid. Each tick label left out is text not laid out or drawn."""
    for ax in above:
        ax.sharex(bottom)
        ax.tick_params(axis="x", labelbottom=False)


def fig_y(fig, from_top_in: float) -> float:
    """The figure coordinate (0 bottom, 1 top) ``from_top_in`` inches below the top edge of ``fig``
    (where a suptitle goes, given ``va="top"``)."""
    return 1.0 - from_top_in / fig.get_size_inches()[1]


def legend_size_in(fig, *legends) -> tuple[float, float]:
    """The largest width and the largest height [inch] that ``legends`` of ``fig`` take from the
    point they are anchored at: each one's box and its ``borderaxespad`` between that point and
    the box. Only the legends' own entries are laid out, not the rest of the figure."""
    renderer = fig.canvas.get_renderer()
    w = h = 0.0
    for lg in legends:
        b = lg.get_window_extent(renderer)
        pad_in = lg.borderaxespad * lg.prop.get_size_in_points() / 72.0
        w, h = max(w, b.width / fig.dpi + pad_in), max(h, b.height / fig.dpi + pad_in)
    return w, h


def hung_legend_margin_in(fig, m: Margins, side: str, offset: float, legend_in: float,
                          foot_in: float = 0.08) -> float:
    """The ``side`` margin [inch] (``"bottom"`` or ``"right"``) in which a legend ``legend_in``
    inches deep fits, hung from the last row (bottom) or column (right) of panels ``offset``
    panel heights (widths) outside it (its ``bbox_to_anchor`` of ``-offset`` or ``1 + offset``),
    with ``foot_in`` inches left to the figure edge.

    With n panels of size p across the figure (size s, far margin f, gaps g) and the margin b:
    ``b = offset * p + legend_in + foot_in`` and ``p = (s - f - b - (n - 1) g) / n``, so
    ``b = (offset (s - f - (n - 1) g) / n + legend_in + foot_in) / (1 + offset / n)``."""
    w_in, h_in = fig.get_size_inches()
    nrows, ncols = fig.axes[0].get_gridspec().get_geometry()
    if side == "bottom":
        s, far, n, gap = h_in, m.top_in, nrows, m.hspace_in
    elif side == "right":
        s, far, n, gap = w_in, m.left_in, ncols, m.wspace_in
    else:
        raise ValueError(f"side must be 'bottom' or 'right', not {side!r}")
    return (offset * (s - far - (n - 1) * gap) / n + legend_in + foot_in) / (1.0 + offset / n)
