"""Print-ready wings: a lofted wing made into pieces that a fused-filament printer can print and
that mount on the vehicle (see ``docs/fabrication.md``).

    job = fabricate(table, FabricationOptions(bed_m=(0.25, 0.21, 0.21), spar_diameter_m=0.003))
    write_print_job(job, "out/wing", force=False)      # out/wing-wing-1.stl, ..., wing.3mf, wing-print.json

:class:`FabricationOptions` checks its values when made; :func:`fabricate` checks them against
the wing (a spar thicker than a section, a bed smaller than a piece) and names the field and the
station. The slicer check lives in :mod:`airfoil_tool.fabrication.slicer`.
"""

from airfoil_tool.fabrication.job import Piece, PrintJob, fabricate, job_paths, write_print_job
from airfoil_tool.fabrication.options import FabricationOptions, parse_bed

__all__ = ["FabricationOptions", "Piece", "PrintJob", "fabricate", "job_paths", "parse_bed", "write_print_job"]
