"""Polars: the data model (:mod:`.model`) and the file readers / writer (:mod:`.formats`).

Public API::

    Polar, PolarSet, COLUMNS            # data model and interpolation
    read_polar(path) -> Polar           # content-detected reader
    load_polars(*paths) -> (PolarSet, [(file, reason)])
    write_xflr5(polar, path, force=False) -> Path
    xflr5_filename(polar) -> str
"""

from airfoil_tool.polars.model import COLUMNS, SUMMARY_COLUMNS, Polar, PolarSet, summarize
from airfoil_tool.polars.formats import load_polars, read_polar, write_xflr5, xflr5_filename

__all__ = ["COLUMNS", "SUMMARY_COLUMNS", "Polar", "PolarSet", "summarize", "read_polar", "load_polars", "write_xflr5",
           "xflr5_filename"]
