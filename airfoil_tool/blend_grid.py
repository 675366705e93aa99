"""A grid of two-parent blends and their polars, computed once and kept in the polar store.

The paper picks its blend ratios by hand (26 % and 60 % S1223 in SD7037, Sec. "Candidate Airfoils and
Screening Procedure"). The optimizer (:mod:`airfoil_tool.optimize`) instead chooses the section of each
span segment among its candidate foils, and a blend grid adds the blends of two parents at a grid of
ratios to those candidates, so the blend ratio becomes a variable of the search.

Each blend is :func:`airfoil_tool.geometry.blend` of the parents (``ratio`` = the weight of the first)
and is named :func:`blend_id` (``s1223-sd7037-30`` for 30 % S1223). Its polars at the requested
Reynolds numbers and settings are gathered like a design's (:func:`airfoil_tool.polars.store.gather_polars`:
the bundled polars, then the polar store, else computed with the settings' backend and put in the
store), so only the first run pays for XFOIL; :attr:`BlendGrid.wall_s` and :attr:`BlendGrid.computed` say
what it cost.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

from airfoil_tool.errors import InputError

#: the default grid of blend ratios (weight of the first parent) [-]
DEFAULT_RATIOS = tuple(round(0.1 * k, 10) for k in range(1, 10))


def blend_id(parent_a: str, parent_b: str, ratio: float) -> str:
    """The foil id of the blend of ``parent_a`` and ``parent_b`` with ``ratio`` of the first:
    ``<a>-<b>-<percent>`` (``s1223-sd7037-26``)."""
    from airfoil_tool.ids import check_id, foil_key

    pct = 100.0 * ratio
    tag = f"{pct:.0f}" if abs(pct - round(pct)) < 1e-9 else f"{pct:g}".replace(".", "p")
    return check_id(f"{foil_key(parent_a)}-{foil_key(parent_b)}-{tag}", field="blend")


@dataclass(frozen=True)
class BlendGrid:
    """The blends of one grid and their polars.

    ``parents``: the two parent ids; ``ratios``: the weights of the first parent [-]; ``foils``: blend
    id -> Airfoil, in the order of ``ratios``; ``polars``: a PolarSet of every blend polar found or
    computed; ``computed``: how many polars this call computed; ``failed``: (blend id, Re, reason) of
    each polar whose computation failed; ``wall_s``: the wall time of the call [s].
    """

    parents: tuple[str, str]
    ratios: tuple[float, ...]
    foils: dict
    polars: object
    computed: int
    failed: tuple[tuple[str, float, str], ...]
    wall_s: float

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(self.foils)


def check_ratios(ratios: Sequence[float]) -> tuple[float, ...]:
    """``ratios`` as a tuple of distinct finite weights in (0, 1), or an InputError naming ``ratios``."""
    out = []
    for r in ratios:
        r = float(r)
        if not (math.isfinite(r) and 0.0 < r < 1.0):
            raise InputError(f"blend ratio {r:g} must be between 0 and 1 (the weight of the first parent)",
                             field="ratios")
        if any(abs(r - q) < 1e-9 for q in out):
            raise InputError(f"blend ratio {r:g} is given twice", field="ratios")
        out.append(r)
    if not out:
        raise InputError("the grid of blend ratios is empty", field="ratios")
    if len(out) > 99:
        raise InputError(f"{len(out)} blend ratios: at most 99", field="ratios")
    return tuple(out)


def blend_grid(parent_a: str, parent_b: str, ratios: Sequence[float], re_values: Sequence[float],
               settings, *, store=None, workers: int | None = None, method: str = "arc",
               on_done: Callable | None = None) -> BlendGrid:
    """The blends of ``parent_a`` and ``parent_b`` (ids or coordinate files) at ``ratios`` and their
    polars at ``re_values`` [-] with ``settings`` (a :class:`~airfoil_tool.polars.identity.PolarSettings`).

    ``store``: the polar store (default the user's); ``workers``: processes of the computation;
    ``on_done(run)`` per computed polar. A parent that cannot be loaded raises InputError naming
    ``parents``; the grid's values name ``ratios``.
    """
    from airfoil_tool.geometry import blend, load_foil
    from airfoil_tool.polars.store import bundled_source, gather_polars

    t0 = time.perf_counter()
    rs = check_ratios(ratios)
    parents = []
    for p in (parent_a, parent_b):
        try:
            parents.append(load_foil(p))
        except InputError as e:
            raise InputError(f"parent '{p}': {e.message}", field="parents") from None
    from pathlib import Path

    ids = [Path(str(p)).stem if Path(str(p)).is_file() else str(p) for p in (parent_a, parent_b)]
    foils = {}
    for r in rs:
        name = blend_id(ids[0], ids[1], r)
        foils[name] = blend(parents[0], parents[1], r, method=method, name=name)
    src = bundled_source()
    g = gather_polars(foils, list(re_values), settings, sources=[src] if src.path.exists() else [],
                      store=store, workers=workers, on_done=on_done)
    return BlendGrid((ids[0], ids[1]), rs, foils, g.polars, len(g.computed),
                     tuple((p.foil, float(p.re), p.error or "failed") for p in g.failed),
                     time.perf_counter() - t0)


def grid_of_design(cfg, settings, parents: Sequence[str] | None = None, ratios: Sequence[float] | None = None,
                   *, store=None, on_done: Callable | None = None) -> BlendGrid | None:
    """The blend grid a design file asks for (``[optimize] blend`` and ``blend_ratios``; ``parents``
    and ``ratios`` override them), at the Reynolds numbers of its ``[polars] re`` with ``settings``
    (:func:`airfoil_tool.design.polar_settings` of the file); None when no parents are given. Errors
    name the design file's keys."""
    from airfoil_tool.errors import fields_named

    o = cfg["optimize"]
    pa = tuple(parents) if parents else tuple(o["blend"])
    if not pa:
        return None
    if len(pa) != 2:
        raise InputError(f"give two parent foils, not {len(pa)}", field="parents")
    rs = tuple(ratios) if ratios else (tuple(o["blend_ratios"]) or DEFAULT_RATIOS)
    keys = {}                 # the values read from the file are named by its keys; overrides by the caller
    if not parents:
        keys["parents"] = "[optimize] blend"
    if not ratios:
        keys["ratios"] = "[optimize] blend_ratios"
    with fields_named(keys, as_keys=True, path=cfg.source):
        return blend_grid(pa[0], pa[1], rs, cfg["polars"]["re"], settings, store=store,
                          workers=cfg["polars"]["workers"] or None, on_done=on_done)
