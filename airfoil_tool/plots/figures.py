"""Figure files: the accepted formats, the check before drawing, and the atomic save.

A figure's format follows the extension of its path (:data:`FIGURE_SUFFIXES`; PNG files are
compressed at :data:`PNG_COMPRESS_LEVEL`). Files are written to a temporary file beside the
target and renamed (:func:`airfoil_tool.fileio.atomic_path`), and an existing file is replaced
only with ``force``. matplotlib is imported only when saving.
"""

from __future__ import annotations

from pathlib import Path

from airfoil_tool.errors import InputError

#: figure formats, chosen by the path's extension
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")

#: zlib level of the PNG files: 3 encodes in about half the time of the default 6, for files 2-30 %
#: larger (the pixels are the same)
PNG_COMPRESS_LEVEL = 3


def encoder_options(suffix: str) -> dict:
    """Extra ``savefig`` keywords for a file named with ``suffix``: for ``.png`` the compression
    level :data:`PNG_COMPRESS_LEVEL`, else none."""
    return {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if suffix.lower() == ".png" else {}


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
    """Save the matplotlib ``fig`` to ``path`` (format by extension, atomic) and close it."""
    import matplotlib.pyplot as plt

    from airfoil_tool.fileio import atomic_path

    try:
        p = check_figure_path(path, force)
        with atomic_path(p, force) as tmp:
            fig.savefig(tmp, format=p.suffix.lstrip(".").lower(), dpi=dpi, **encoder_options(p.suffix))
    finally:
        plt.close(fig)
    return p
