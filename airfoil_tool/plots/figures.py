"""Figure files: the accepted formats, the check before drawing, and the atomic save.

A figure's format follows the extension of its path (:data:`FIGURE_SUFFIXES`). Files are written
to a temporary file beside the target and renamed (:func:`airfoil_tool.fileio.atomic_path`), and
an existing file is replaced only with ``force``. PNG files are written by :func:`encode_png`:
matplotlib draws the pixels, this module deflates them (see there why not PIL). matplotlib is
imported only when saving.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError

#: figure formats, chosen by the path's extension
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")

#: the text sizes [pt] of the toolkit's figures: those the figure functions set and matplotlib's
#: defaults (10 for tick labels, axis labels and legends, 12 for titles)
TEXT_SIZES_PT = (7.0, 7.5, 8.0, 9.0, 10.0, 11.0, 12.0)

#: zlib level of the PNG files: 3 deflates in about half the time of the default 6, for files
#: 2-30 % larger (the pixels are the same)
PNG_COMPRESS_LEVEL = 3


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(rgba, dpi: float, software: str | None = None, level: int = PNG_COMPRESS_LEVEL) -> bytes:
    """The PNG file (8-bit RGBA, colour type 6) of the ``(height, width, 4)`` uint8 array ``rgba``,
    its resolution ``dpi`` [dots per inch] in a ``pHYs`` chunk (pixels per metre) and ``software``
    in a ``tEXt`` chunk.

    Every row goes unfiltered (PNG filter type 0) into one zlib stream of ``level``. The toolkit's
    figures are mostly runs of one colour, which deflate finds as well with or without a row
    filter: the files come out the size PIL's writer makes at the same level, which tries five
    filters on every row first and so takes about three times as long."""
    a = np.ascontiguousarray(rgba, dtype=np.uint8)
    if a.ndim != 3 or a.shape[2] != 4:
        raise ValueError(f"need a (height, width, 4) array, not {a.shape}")
    h, w = a.shape[:2]
    raw = np.empty((h, 4 * w + 1), np.uint8)
    raw[:, 0] = 0                                   # filter type of each row: none
    raw[:, 1:] = a.reshape(h, 4 * w)
    ppm = int(round(dpi / 0.0254))
    out = [b"\x89PNG\r\n\x1a\n", _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)),
           _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1))]
    if software:
        out.append(_chunk(b"tEXt", b"Software\0" + software.encode("latin-1", "replace")))
    out += [_chunk(b"IDAT", zlib.compress(raw, level)), _chunk(b"IEND", b"")]
    return b"".join(out)


def write_figure(fig, target, suffix: str, dpi: float) -> None:
    """Write the matplotlib ``fig`` to ``target`` (a path, or a binary file) in the format of
    ``suffix`` (``.png``, ``.svg`` or ``.pdf``) at ``dpi``. A PNG is drawn by matplotlib (its
    ``rgba`` output: the pixels its PNG would hold) and encoded by :func:`encode_png`."""
    import io

    import matplotlib

    fmt = suffix.lower().lstrip(".")
    if fmt != "png":
        fig.savefig(target, format=fmt, dpi=dpi)
        return
    buf = io.BytesIO()
    fig.savefig(buf, format="rgba", dpi=dpi)
    w, h = int(fig.get_figwidth() * dpi), int(fig.get_figheight() * dpi)   # as matplotlib's canvas
    pixels = buf.getbuffer()
    if len(pixels) != 4 * w * h:                    # pragma: no cover - a canvas sized otherwise
        del pixels
        fig.savefig(target, format="png", dpi=dpi)
        return
    data = encode_png(np.frombuffer(pixels, np.uint8).reshape(h, w, 4), dpi,
                      software=f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/")
    del pixels
    if hasattr(target, "write"):
        target.write(data)
    else:
        Path(target).write_bytes(data)


def warm_fonts(sizes_pt=TEXT_SIZES_PT) -> None:
    """Have matplotlib find its text font at each of ``sizes_pt`` once, in this process.

    matplotlib caches the font file it finds for a text by the text's whole font properties, the
    size included, and each first look-up scores every installed font (about 12 ms for each size
    here); a process forked after this finds them cached. The look-up is the one text layout and
    drawing make (each family of the default properties, ``fallback_to_default=False``). The
    opened font files are not kept: matplotlib opens them anew in a forked process."""
    from matplotlib.font_manager import FontProperties, fontManager

    for size in sizes_pt:
        prop = FontProperties(size=size)
        for family in prop.get_family():
            p = prop.copy()
            p.set_family(family)
            fontManager.findfont(p, fallback_to_default=False)


def check_figure_path(path: str | Path, force: bool = False) -> Path:
    """Return ``path`` as a Path if a figure may be written there.

    Raises :class:`InputError` naming the field ``path`` for an extension outside
    :data:`FIGURE_SUFFIXES`, and naming the file when it exists and ``force`` is false.
    """
    from airfoil_tool.fileio import check_writable

    p = Path(path)
    if p.suffix.lower() not in FIGURE_SUFFIXES:
        raise InputError(f"'{p}': unknown figure format '{p.suffix}'; use {', '.join(FIGURE_SUFFIXES)}",
                         field="path")
    return check_writable(p, force)


def save_figure(fig, path: str | Path, force: bool = False, dpi: int = 150) -> Path:
    """Save the matplotlib ``fig`` to ``path`` (format by extension, atomic; :func:`write_figure`)
    and close it."""
    import matplotlib.pyplot as plt

    from airfoil_tool.fileio import atomic_path

    try:
        p = check_figure_path(path, force)
        with atomic_path(p, force) as tmp:
            write_figure(fig, tmp, p.suffix, dpi)
    finally:
        plt.close(fig)
    return p
