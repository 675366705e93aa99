"""Polars: the data model (:mod:`.model`), the file readers / writer (:mod:`.formats`), what a
polar is (:mod:`.identity`) and the polar store (:mod:`.store`).

Public API::

    Polar, PolarSet, COLUMNS            # data model and interpolation (PolarSet(..., ncrit=, mach=))
    read_polar(path) -> Polar           # content-detected reader
    load_polars(*paths) -> (PolarSet, [(file, reason)])   # with each sidecar's identity
    write_xflr5(polar, path, force=False) -> Path
    xflr5_filename(polar) -> str
    PolarIdentity, PolarRecord, PolarSettings, geometry_hash   # identity.py
    PolarStore, gather_polars, write_polars                     # store.py (imported on use)
"""

from airfoil_tool.polars.model import COLUMNS, SUMMARY_COLUMNS, Polar, PolarSet, summarize
from airfoil_tool.polars.formats import load_polars, read_polar, write_xflr5, xflr5_filename
from airfoil_tool.polars.identity import PolarIdentity, PolarRecord, PolarSettings, geometry_hash

__all__ = ["COLUMNS", "SUMMARY_COLUMNS", "Polar", "PolarSet", "summarize", "read_polar", "load_polars", "write_xflr5",
           "xflr5_filename", "PolarIdentity", "PolarRecord", "PolarSettings", "geometry_hash"]
