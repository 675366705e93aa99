"""Write (or check) the identity sidecars of the bundled polars from their documented settings.

The bundled XFLR5 files were computed before polars carried sidecars; README.md in this folder
documents how (command, XFOIL version, alpha grid, Ncrit, panels, iterations, date). This script
turns those settings into one ``<stem>.polar.json`` per polar, through the same code path as
``airfoil polar``: the foil is read from ``data/coordinates/<id>.dat`` and
:meth:`~airfoil_tool.polars.identity.PolarSettings.identity` hashes its coordinates as analysed.
Converged points are the rows of each file, attempted points the documented alpha grid.

    python data/polars/make_sidecars.py            # write the missing sidecars
    python data/polars/make_sidecars.py --force    # rewrite every sidecar
    python data/polars/make_sidecars.py --check    # exit 1 if a sidecar differs from what it would write
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from airfoil_tool.geometry import read_airfoil
from airfoil_tool.paths import coordinates_dir, polars_dir
from airfoil_tool.polars.formats import read_polar
from airfoil_tool.polars.identity import (PolarRecord, PolarSettings, alpha_grid, read_record,
                                          sidecar_path, text_sha256, write_record)

#: the settings README.md documents for every bundled polar
SETTINGS = PolarSettings(alphas_deg=alpha_grid(-4.0, 20.0, 0.5), ncrit=9.0, mach=0.0,
                         xtr_forced=(1.0, 1.0), panels=160, iterations=100, backend="xfoil")
BACKEND_VERSION = "6.99"
DATE = "2026-12-12"


def bundled_records(polars_root: Path | None = None,
                    coords_root: Path | None = None) -> list[tuple[Path, PolarRecord]]:
    """(polar file, the record its documented settings give) for every bundled polar file."""
    polars_root = Path(polars_root or polars_dir())
    coords_root = Path(coords_root or coordinates_dir())
    out = []
    for f in sorted(polars_root.glob("*/*.txt")):
        pol = read_polar(f)
        foil_id = f.parent.name
        foil = read_airfoil(coords_root / f"{foil_id}.dat").with_name(foil_id)
        ident = SETTINGS.identity(foil_id, foil, pol.re, BACKEND_VERSION)
        rec = PolarRecord(ident, attempted=len(SETTINGS.alphas_deg), converged=len(pol.data),
                          date=DATE, polar_sha256=text_sha256(f.read_bytes()))
        out.append((f, rec))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force", action="store_true", help="rewrite sidecars that exist")
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 on a difference")
    args = ap.parse_args(argv)
    written = same = 0
    bad = []
    for f, rec in bundled_records():
        old = read_record(f) if sidecar_path(f).exists() else None
        if args.check:
            if old != rec:
                bad.append(f"{sidecar_path(f).name}: "
                           + ("missing" if old is None else "differs from the documented settings"))
            else:
                same += 1
            continue
        if old is not None and not args.force:
            same += 1
            continue
        write_record(rec, f)
        written += 1
    for line in bad:
        print(line, file=sys.stderr)
    print(f"{written} written, {same} unchanged, {len(bad)} differing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
