"""One colour per foil, the same in every figure.

:func:`foil_color` keys the colour by the foil's id (:func:`airfoil_tool.ids.foil_key`, so
``Franky-2``, ``franky 2`` and ``franky_2`` share one): the paper's ten foils have fixed colours
(the parents and their blends in one family: S1223 red, SD7037 blue, Franky and Franky-2 between
them), any other foil takes a colour from a second list by a stable hash of its id, so it keeps
its colour from run to run. :func:`run_color` does the same for the simulation runs of a design.
Pure Python: no matplotlib import.
"""

from __future__ import annotations

import hashlib

#: the paper's candidates and blends -> colour (hex)
FOIL_COLORS: dict[str, str] = {
    "s1223": "#c0392b",      # parent A: red
    "sd7037": "#1f5fa8",     # parent B: blue
    "franky": "#7b3fa0",     # 26 % S1223 + 74 % SD7037: purple, nearer the blue parent
    "franky-2": "#e67e22",   # 60 % S1223: orange, nearer the red parent
    "ag14": "#00acc1",       # cyan
    "rg14": "#8d6e63",       # brown
    "rg15": "#2e7d32",       # green
    "sd7032": "#f06292",     # pink
    "sd7062": "#c9a000",     # gold
    "naca4412": "#424242",   # dark grey
}

#: colours for foils outside :data:`FOIL_COLORS` (picked by a hash of the id)
OTHER_COLORS = ("#17becf", "#bcbd22", "#9467bd", "#8c564b", "#ff7f0e", "#1a5276", "#7d6608",
                "#641e16", "#0e6655", "#a04000")

#: simulation runs of a design -> colour (the design wing's two models, the paper's wing)
RUN_COLORS: dict[str, str] = {
    "design wing, bemt aero": "#1f5fa8",
    "design wing, paper aero": "#5dade2",
    "paper wing, paper aero": "#c0392b",
}


def foil_color(foil: str) -> str:
    """The colour (hex) of ``foil`` in every figure of the toolkit (by the one foil-id rule,
    :func:`airfoil_tool.ids.foil_key`: ``Franky-2`` and ``franky_2`` share a colour, ``franky``
    has another)."""
    from airfoil_tool.ids import foil_key

    k = foil_key(str(foil))
    known = {foil_key(n): c for n, c in FOIL_COLORS.items()}
    if k in known:
        return known[k]
    h = int(hashlib.sha1(k.encode("utf-8")).hexdigest(), 16)
    return OTHER_COLORS[h % len(OTHER_COLORS)]


def foil_colors(foils) -> dict[str, str]:
    """``{foil: foil_color(foil)}`` for every foil of ``foils`` (in their order)."""
    return {f: foil_color(f) for f in foils}


def run_color(label: str, index: int = 0) -> str:
    """The colour of a design's simulation run ``label`` (others by their position)."""
    if label in RUN_COLORS:
        return RUN_COLORS[label]
    return OTHER_COLORS[index % len(OTHER_COLORS)]
