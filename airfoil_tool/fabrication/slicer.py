"""Slice a piece with PrusaSlicer (headless) and read what the G-code says.

The project ships a PrusaSlicer profile (``data/slicer/prusaslicer-250x210x210-0.2mm-pla.ini``:
0.2 mm layers, 0.4 mm nozzle, PLA, 15 % infill, automatic supports at 45 deg, relative
extrusion). :func:`slice_mesh` runs ``prusa-slicer --export-gcode --dont-arrange`` on one STL
(the piece keeps its place on the bed) with that profile and the bed of the job, and
:func:`read_gcode` adds up the filament of every extrusion move by the feature the slicer tags
it with (``;TYPE:Support material`` ...), the bounding box of the extrusion, and the estimates
the slicer writes (print time, filament length, volume, mass).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from airfoil_tool.errors import EnvironmentProblem, SolverError

PROGRAM = "prusa-slicer"
INSTALL_HINT = "PrusaSlicer is not installed (Debian: apt-get install prusa-slicer)"


def shipped_config() -> Path:
    """The slicer profile the project ships."""
    from airfoil_tool.paths import data_dir

    return data_dir() / "slicer" / "prusaslicer-250x210x210-0.2mm-pla.ini"


def find_slicer() -> str | None:
    """The path of ``prusa-slicer``, or None."""
    return shutil.which(PROGRAM)


@dataclass(frozen=True)
class SliceResult:
    """What the slicer made of one piece.

    print_time_s: the slicer's estimate (normal mode); filament_mm / filament_cm3 / filament_g:
    its totals; extruded_mm: filament length per feature (``"Support material"``, ``"Perimeter"``,
    ...), from the moves; support_fraction: support and support interface over all extrusion;
    bounds_mm: ((x, y, z) min, max) of every extrusion move; layers: the number of layer changes.
    """

    print_time_s: float
    filament_mm: float
    filament_cm3: float
    filament_g: float
    support_fraction: float
    extruded_mm: dict = field(default_factory=dict)
    bounds_mm: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    layers: int = 0

    def inside(self, bed_mm, tol_mm: float = 0.01) -> bool:
        """Every extrusion move lies on the bed (0..width, 0..depth) and below its height."""
        (x0, y0, z0), (x1, y1, z1) = self.bounds_mm
        return (x0 >= -tol_mm and y0 >= -tol_mm and x1 <= bed_mm[0] + tol_mm and y1 <= bed_mm[1] + tol_mm
                and z1 <= bed_mm[2] + tol_mm)

    @property
    def support_cm3(self) -> float:
        return self.support_fraction * self.filament_cm3

    def to_dict(self) -> dict:
        return {"print_time_s": self.print_time_s, "print_time": format_duration(self.print_time_s),
                "filament_mm": self.filament_mm, "filament_cm3": self.filament_cm3, "filament_g": self.filament_g,
                "support_fraction": self.support_fraction, "support_cm3": self.support_cm3,
                "extruded_mm": dict(self.extruded_mm), "bounds_mm": [list(b) for b in self.bounds_mm],
                "layers": self.layers}


def parse_duration(text: str) -> float:
    """``"1d 2h 3m 4s"`` -> seconds."""
    units = {"d": 86400, "h": 3600, "m": 60, "s": 1}
    return float(sum(int(n) * units[u] for n, u in re.findall(r"(\d+)\s*([dhms])", text)))


def format_duration(seconds: float) -> str:
    s = int(round(seconds))
    d, s = divmod(s, 86400)
    h, s = divmod(s, 3600)
    m, _ = divmod(s, 60)
    return (f"{d} d " if d else "") + f"{h} h {m:02d} min"


_WORD = re.compile(r"([XYZE])(-?\d*\.?\d+)")


def read_gcode(path) -> SliceResult:
    """Read a PrusaSlicer G-code written with relative extrusion (see the module docstring)."""
    extruded: dict[str, float] = {}
    kind = "unknown"
    x = y = z = 0.0
    lo = [float("inf")] * 3
    hi = [float("-inf")] * 3
    meta: dict[str, str] = {}
    layers = 0
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if line.startswith(";"):
                if line.startswith(";TYPE:"):
                    kind = line[6:].strip()
                elif line.startswith(";LAYER_CHANGE"):
                    layers += 1
                elif " = " in line:
                    k, _, v = line[1:].partition(" = ")
                    meta[k.strip()] = v.strip()
                continue
            if not (line.startswith("G1 ") or line.startswith("G0 ")):
                continue
            words = dict(_WORD.findall(line.split(";", 1)[0]))
            moved = "X" in words or "Y" in words
            x = float(words.get("X", x))
            y = float(words.get("Y", y))
            z = float(words.get("Z", z))
            e = float(words.get("E", 0.0))
            if moved and e > 0:
                extruded[kind] = extruded.get(kind, 0.0) + e
                for i, c in enumerate((x, y, z)):
                    lo[i] = min(lo[i], c)
                    hi[i] = max(hi[i], c)
    total = sum(extruded.values())
    support = sum(v for k, v in extruded.items() if k.lower().startswith("support"))

    def num(key):
        try:
            return float(meta.get(key, "nan"))
        except ValueError:
            return float("nan")

    return SliceResult(
        print_time_s=parse_duration(meta.get("estimated printing time (normal mode)", "")),
        filament_mm=num("filament used [mm]"), filament_cm3=num("filament used [cm3]"),
        filament_g=num("filament used [g]"), support_fraction=support / total if total > 0 else 0.0,
        extruded_mm=extruded, bounds_mm=(tuple(lo), tuple(hi)), layers=layers)


def slice_mesh(stl_path, gcode_path, *, config=None, bed_mm: tuple | None = None,
               timeout_s: float = 1800.0) -> SliceResult:
    """Slice ``stl_path`` into ``gcode_path`` with the shipped profile (or ``config``) and the bed
    ``bed_mm`` (width, depth, height; default the profile's); the piece keeps its place.

    Raises :class:`EnvironmentProblem` when PrusaSlicer is missing, :class:`SolverError` with the
    slicer's own last message when it fails (for instance an object outside the bed)."""
    exe = find_slicer()
    if exe is None:
        raise EnvironmentProblem(INSTALL_HINT)
    cfg = Path(config) if config is not None else shipped_config()
    cmd = [exe, "--export-gcode", "--dont-arrange", "--loglevel", "1", "--load", str(cfg)]
    if bed_mm is not None:
        w, d, h = (float(v) for v in bed_mm)
        cmd += ["--bed-shape", f"0x0,{w:g}x0,{w:g}x{d:g},0x{d:g}", "--max-print-height", f"{h:g}"]
    cmd += ["--output", str(gcode_path), str(stl_path)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        raise SolverError(f"PrusaSlicer did not finish within {timeout_s:g} s", path=stl_path) from None
    if proc.returncode != 0 or not Path(gcode_path).is_file():
        lines = [ln for ln in (proc.stderr + "\n" + proc.stdout).splitlines()
                 if ln.strip() and "[trace]" not in ln and "=>" not in ln]
        why = lines[-1].strip() if lines else f"exit status {proc.returncode}"
        raise SolverError(f"PrusaSlicer failed: {why}", path=stl_path)
    res = read_gcode(gcode_path)
    bed = tuple(bed_mm) if bed_mm is not None else profile_bed(cfg)
    if bed is not None and not res.inside(bed):
        (x0, y0, z0), (x1, y1, z1) = res.bounds_mm
        raise SolverError(f"the sliced piece leaves the {bed[0]:g} x {bed[1]:g} x {bed[2]:g} mm bed: x {x0:.0f}..{x1:.0f}, "
                          f"y {y0:.0f}..{y1:.0f}, z up to {z1:.0f} mm", path=stl_path)
    return res


def profile_bed(config) -> tuple | None:
    """(width, depth, height) mm of a PrusaSlicer profile (``bed_shape``, ``max_print_height``)."""
    text = Path(config).read_text(encoding="utf-8", errors="replace")
    shape = re.search(r"^bed_shape\s*=\s*(.+)$", text, re.M)
    height = re.search(r"^max_print_height\s*=\s*([\d.]+)", text, re.M)
    if not shape or not height:
        return None
    pts = [tuple(float(v) for v in q.split("x")) for q in shape.group(1).split(",")]
    return (max(p[0] for p in pts), max(p[1] for p in pts), float(height.group(1)))


def slice_job(job, stl_paths, workdir, *, config=None) -> dict:
    """Slice every piece of a :class:`~airfoil_tool.fabrication.PrintJob` from its written STL
    (``stl_paths``: piece name -> path, e.g. from :func:`~airfoil_tool.fabrication.write_print_job`)
    on the job's bed, G-code into ``workdir``. Returns ``{"pieces": {name: SliceResult.to_dict()},
    "print_time_s", "print_time", "filament_g", "filament_cm3", "support_cm3",
    "support_fraction"}`` (the totals for a design report)."""
    bed = tuple(b * 1000.0 for b in job.options.bed_m)
    out, t, g, v, s = {}, 0.0, 0.0, 0.0, 0.0
    for p in job.pieces:
        res = slice_mesh(stl_paths[p.name], Path(workdir) / f"{p.name}.gcode", config=config, bed_mm=bed)
        out[p.name] = res.to_dict()
        t += res.print_time_s
        g += res.filament_g
        v += res.filament_cm3
        s += res.support_cm3
    return {"pieces": out, "print_time_s": t, "print_time": format_duration(t), "filament_g": g,
            "filament_cm3": v, "support_cm3": s, "support_fraction": s / v if v > 0 else 0.0}
