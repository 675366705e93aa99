"""The design file (``DESIGN.toml``) of ``airfoil design``: schema, defaults and validation.

Every key is known in advance; an unknown key or a value of the wrong type is an
:class:`~airfoil_tool.errors.InputError` that names the file and the key
(``design.toml: [planform] omega_rad_s: expected a number, got 'fast'``).
Units are SI and named in the key, as everywhere in the toolkit; angles in degrees at this edge.

The loader checks the file's form (known sections and keys, types, choices, list lengths) and the
rules that belong to the design file itself (one blend ratio per blend name, ...). What a library
stage checks on its own inputs (radii, chord law, station count, wing count) is checked by that
stage, and :mod:`airfoil_tool.design` names the key of the value it came from.

A key whose default is ``None`` takes its value from elsewhere: ``[planform] wings`` is the
vehicle's ``[wings] count`` unless the design sets it (and then the two must agree).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from airfoil_tool.errors import InputError
from airfoil_tool.paper import SPIN_RATE_RAD_S

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

CANDIDATES = ["ag14", "rg14", "rg15", "s1223", "sd7032", "sd7037", "sd7062", "naca4412"]

_NUM = "number"
_INT = "integer"
_STR = "string"
_BOOL = "boolean"
_BOUNDS = "bounds"

# section -> key -> (kind, default). kind is a scalar kind, or ("list", kind[, length]).
SCHEMA: dict[str, dict[str, tuple[Any, Any]]] = {
    "design": {
        "name": (_STR, "paper"),
        "description": (_STR, ""),
    },
    "blend": {
        "parent_a": (_STR, "s1223"),
        "parent_b": (_STR, "sd7037"),
        "names": (("list", _STR), ["franky", "franky-2"]),
        "ratios": (("list", _NUM), [0.26, 0.60]),
        "method": (_STR, "arc"),
    },
    "candidates": {
        "foils": (("list", _STR), CANDIDATES + ["franky", "franky-2"]),
    },
    "polars": {
        "paths": (("list", _STR), []),
        "re": (("list", _NUM), [20e3, 30e3, 40e3, 50e3, 60e3, 70e3, 80e3, 90e3, 100e3, 130e3, 160e3, 200e3]),
        "alpha_deg": (("list", _NUM, 3), [-4.0, 20.0, 0.5]),
        "ncrit": (_NUM, 9.0),
        "backend": (_STR, "xfoil"),
        "workers": (_INT, 0),
    },
    "screen": {
        "re_min": (_NUM, 30e3),
        "re_max": (_NUM, 100e3),
        "alpha_min_deg": (_NUM, 0.0),
        "alpha_max_deg": (_NUM, 15.0),
        "min_cl": (_NUM, 0.5),
        "keep": (_INT, 5),
        "always_keep": (("list", _STR), ["franky", "franky-2"]),
    },
    "score": {
        "re_start": (_NUM, 30e3),
        "re_stop": (_NUM, 100e3),
        "re_step": (_NUM, 10e3),
        "weights": (("list", _NUM, 3), [0.5, 0.3, 0.2]),
        "norm": (_STR, "max"),
        "cpmin": (_STR, "reward"),
    },
    "planform": {
        "omega_rad_s": (_NUM, SPIN_RATE_RAD_S),
        "r_root_m": (_NUM, 0.40),
        "r_tip_m": (_NUM, 0.65),
        "n_stations": (_INT, 30),
        "chord_r_m": (("list", _NUM), [0.40, 0.45, 0.50, 0.65]),
        "chord_m": (("list", _NUM), [0.10, 0.19, 0.285, 0.24]),
        "wings": (_INT, None),               # None: the vehicle's [wings] count
        "winglet_height_m": (_NUM, 0.0),
        "twist_limit_F": (_NUM, 0.5),
        "match_spin": (_BOOL, True),
        "units": (_STR, "mm"),
    },
    "simulate": {
        "vehicle": (_STR, "paper-sim"),
        "aero": (("list", _STR), ["paper", "bemt"]),
        "duration_s": (_NUM, 30.0),
        "dt_s": (_NUM, 1e-3),
    },
    "optimize": {                            # airfoil optimize DESIGN.toml (airfoil_tool.optimize)
        "objective": (_STR, "power_reduction"),
        "aero": (_STR, "bemt"),
        "free": (("list", _STR), []),        # empty: the optimizer's default variables
        "bounds": (_BOUNDS, {}),             # [optimize.bounds] NAME = [MIN, MAX]
        "foils": (("list", _STR), []),       # empty: the optimizer's default candidates
        "alpha_margin_deg": (_NUM, 1.0),
        "popsize": (_INT, 10),
        "maxiter": (_INT, 30),
        "seed": (_INT, 1),
        "workers": (_INT, 2),                # worker processes of the search (design --optimize)
        "blend": (("list", _STR), []),       # two parents: their blend grid joins the candidate foils
        "blend_ratios": (("list", _NUM), []),  # the grid's weights of the first parent (empty: 0.1..0.9)
    },
    "fabrication": {                         # print-ready pieces of the designed wing (airfoil_tool.fabrication)
        "print": (_BOOL, False),             # true: split, orient, thicken the TE, write print/ pieces
        "bed_mm": (("list", _NUM, 3), [250.0, 210.0, 210.0]),   # printer bed width, depth, height [mm]
        "te_min_mm": (_NUM, 0.8),            # least trailing-edge thickness [mm]
        "spar_mm": (_NUM, 0.0),              # spar rod diameter [mm] (0: no channel)
        "spar_at": (_NUM, 0.3),              # spar position, a fraction of the root chord [-]
        "wall_mm": (_NUM, 0.0),              # hollow shell wall [mm] (0: solid)
        "mount": (_STR, "none"),             # root mount: none, bolts, tab
        "mirror": (_BOOL, False),            # the wing of the opposite spin direction
        "slice": (_BOOL, False),             # true: PrusaSlicer estimates print time and filament
    },
    "checks": {                              # the design-point checks (airfoil_tool.design_checks)
        "spin_tolerance": (_NUM, 0.02),      # |flown - design spin| / design spin
        "lift_tolerance": (_NUM, 0.05),      # |flown - as-built wing lift| / as-built lift
        "alpha_tolerance_deg": (_NUM, 0.5),  # |as-built - design alpha| at every held station
        "alpha_twist_limited": (_BOOL, False),  # true: also at the twist-limited stations
    },
}

#: the most Reynolds numbers one design scores
MAX_SCORE_RE = 1000

_CHOICES = {
    ("blend", "method"): ("arc", "camber-thickness"),
    ("polars", "backend"): ("xfoil", "neuralfoil"),
    ("score", "norm"): ("max", "minmax"),
    ("score", "cpmin"): ("reward", "penalize"),
    ("planform", "units"): ("mm", "m"),
}


@dataclass(frozen=True)
class DesignConfig:
    """A validated design: ``cfg[section][key]`` with every default filled in.

    ``source`` is the design file as the user named it (``"<defaults>"`` for none); relative
    paths inside it (``[polars] paths``, a ``[simulate] vehicle`` file) are taken from ``base_dir``.
    """

    sections: dict[str, dict[str, Any]]
    source: str = "<defaults>"
    base_dir: Path = field(default_factory=Path.cwd)

    def __getitem__(self, section: str) -> dict[str, Any]:
        return self.sections[section]

    @property
    def label(self) -> str:
        """The design file as a report may show it: ``data/designs/<name>`` for a bundled design,
        otherwise the file name (never an absolute path)."""
        from airfoil_tool.paths import designs_dir

        p = Path(self.source)
        if self.source == "<defaults>":
            return self.source
        try:
            if p.resolve().parent == designs_dir().resolve():
                return f"data/designs/{p.name}"
        except OSError:  # pragma: no cover - unreadable folder
            pass
        return p.name

    def with_values(self, values: dict[str, dict[str, Any]]) -> "DesignConfig":
        """A copy with ``values[section][key]`` set (e.g. from a command-line option), checked
        like the file's own values."""
        raw = {sec: dict(keys) for sec, keys in self.sections.items()}
        for sec, keys in values.items():
            raw.setdefault(sec, {}).update(keys)
        raw = {sec: {k: v for k, v in keys.items() if v is not None} for sec, keys in raw.items()}
        return replace(self, sections=validate(raw, self.source))


def _check(kind, value, where: str, path: str):
    def bad(msg: str):
        raise InputError(f"{where}: {msg}", path=path)

    if isinstance(kind, tuple):
        _, inner, *length = kind
        if not isinstance(value, list):
            bad(f"expected a list, got {value!r}")
        if length and len(value) != length[0]:
            bad(f"expected {length[0]} values, got {len(value)}")
        return [_check(inner, v, f"{where}[{i}]", path) for i, v in enumerate(value)]
    if kind == _NUM:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            bad(f"expected a number, got {value!r}")
        try:
            finite = math.isfinite(value)
        except OverflowError:
            bad(f"the number {str(value)[:12]}... ({len(str(value))} digits) is too large")
        if not finite:
            bad(f"expected a finite number, got {value!r}")
        return float(value)
    if kind == _INT:
        if isinstance(value, bool) or not isinstance(value, int):
            bad(f"expected a whole number, got {value!r}")
        return int(value)
    if kind == _STR:
        if not isinstance(value, str):
            bad(f"expected a string, got {value!r}")
        return value
    if kind == _BOOL:
        if not isinstance(value, bool):
            bad(f"expected true or false, got {value!r}")
        return value
    if kind == _BOUNDS:
        if not isinstance(value, dict):
            bad(f"expected a table of NAME = [MIN, MAX], got {value!r}")
        return {str(k): tuple(_check(("list", _NUM, 2), v, f"{where}.{k}", path)) for k, v in value.items()}
    raise AssertionError(kind)  # pragma: no cover


def validate(raw: dict[str, Any], source: str = "<defaults>") -> dict[str, dict[str, Any]]:
    """Check ``raw`` (parsed TOML) against :data:`SCHEMA`; return sections with defaults filled.

    Every error names ``source`` and the key (``[planform] omega_rad_s: expected a number``).
    """
    out: dict[str, dict[str, Any]] = {}
    for sec, val in raw.items():
        if sec not in SCHEMA:
            raise InputError(f"unknown section [{sec}]; known: {', '.join(SCHEMA)}", path=source)
        if not isinstance(val, dict):
            raise InputError(f"'{sec}' must be a [section] table", path=source)
        for key in val:
            if key not in SCHEMA[sec]:
                raise InputError(f"[{sec}] unknown key '{key}'; known: {', '.join(SCHEMA[sec])}",
                                 path=source)
    for sec, keys in SCHEMA.items():
        given = raw.get(sec, {})
        out[sec] = {}
        for key, (kind, default) in keys.items():
            if key in given:
                v = _check(kind, given[key], f"[{sec}] {key}", source)
                choices = _CHOICES.get((sec, key))
                if choices and v not in choices:
                    raise InputError(f"[{sec}] {key}: '{v}' is not one of {', '.join(choices)}",
                                     path=source)
                out[sec][key] = v
            else:
                out[sec][key] = list(default) if isinstance(default, list) else default
    _semantic_checks(out, source)
    return out


def _semantic_checks(s: dict[str, dict[str, Any]], source: str) -> None:
    """Rules of the design file itself, and early checks of values a late stage would otherwise
    find only after the polars are computed (spin rate, twist limit, Re sweep, simulation)."""
    def bad(msg: str):
        raise InputError(msg, path=source)

    from airfoil_tool.ids import check_id

    b = s["blend"]
    for sec, key, names in (("blend", "names", b["names"]), ("candidates", "foils", s["candidates"]["foils"]),
                            ("screen", "always_keep", s["screen"]["always_keep"])):
        for n in names:
            try:
                check_id(n)
            except InputError as e:
                bad(f"[{sec}] {key}: {e.message}")
    if len(b["names"]) != len(b["ratios"]):
        bad(f"[blend] names has {len(b['names'])} entries but ratios has {len(b['ratios'])}")
    p = s["planform"]
    if p["omega_rad_s"] <= 0:
        bad("[planform] omega_rad_s must be > 0")
    if not 0.0 <= p["twist_limit_F"] < 1.0:
        bad("[planform] twist_limit_F must be in [0, 1) (0 = off)")
    sc = s["score"]
    if sc["re_stop"] < sc["re_start"] or sc["re_step"] <= 0:
        bad("[score] need re_start <= re_stop and re_step > 0")
    n_re = (sc["re_stop"] - sc["re_start"]) / sc["re_step"] + 1
    if not n_re <= MAX_SCORE_RE:
        bad(f"[score] re_start..re_stop in steps of re_step gives {n_re:.3g} Reynolds numbers, above the cap "
            f"of {MAX_SCORE_RE}")
    sim = s["simulate"]
    if not sim["aero"]:
        bad("[simulate] aero: give at least one aero model (paper, bemt)")
    for a in sim["aero"]:
        if a not in ("paper", "bemt"):
            bad(f"[simulate] aero: '{a}' is not one of paper, bemt")
    if sim["duration_s"] <= 0 or sim["dt_s"] <= 0:
        bad("[simulate] duration_s and dt_s must be > 0")
    if not s["candidates"]["foils"]:
        bad("[candidates] foils is empty")
    o = s["optimize"]
    if not 1 <= o["workers"] <= 64:
        bad("[optimize] workers must be a whole number 1..64")
    if o["blend"] and len(o["blend"]) != 2:
        bad(f"[optimize] blend: give two parent foils, not {len(o['blend'])}")
    if o["blend_ratios"] and not o["blend"]:
        bad("[optimize] blend_ratios: give the two parents in [optimize] blend too")
    if o["blend"]:
        from airfoil_tool.blend_grid import check_ratios

        try:
            check_ratios(o["blend_ratios"] or (0.5,))
        except InputError as e:
            bad(f"[optimize] blend_ratios: {e.message}")
        for n in o["blend"]:
            try:
                check_id(n)
            except InputError as e:
                bad(f"[optimize] blend: {e.message}")
    for key, value in s["checks"].items():
        if not isinstance(value, bool) and not value > 0:
            bad(f"[checks] {key} must be > 0")


def load_design(path: str | Path | None) -> DesignConfig:
    """Read and validate a design file; ``None`` gives the bundled paper design."""
    if path is None:
        from airfoil_tool.paths import designs_dir

        path = designs_dir() / "paper.toml"
    p = Path(path)
    if not p.exists():
        raise InputError("no such design file", path=p)
    from airfoil_tool.fileio import read_regular

    try:
        raw = tomllib.loads(read_regular(p, 1 << 20, "design file").decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("is not UTF-8 text", path=p) from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"is not valid TOML ({e})", path=p) from None
    return DesignConfig(validate(raw, str(p)), source=str(p), base_dir=p.parent)
