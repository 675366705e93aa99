"""Safe output files: write to a temporary file in the target folder, then rename.

Never leaves a partial file behind, and never overwrites an existing file unless
``force`` is true.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

from airfoil_tool.errors import InputError


def check_writable(path: str | Path, force: bool = False, *, option: str | None = None) -> Path:
    """Raise :class:`InputError` if ``path`` exists and ``force`` is false; return it as a Path."""
    p = Path(path)
    if p.exists() and not force:
        raise InputError("exists; use --force to overwrite it", path=p)
    if p.exists() and p.is_dir():
        raise InputError("is a directory, not a file", path=p)
    return p


@contextlib.contextmanager
def atomic_path(path: str | Path, force: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    On any exception the temporary file is removed and ``path`` is left untouched.
    The suffix of the temporary file equals that of ``path`` (so writers that dispatch
    on the extension, like trimesh or matplotlib, see the right one).
    """
    p = check_writable(path, force)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=p.suffix or ".tmp", dir=parent)
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
    try:
        yield tmp_path
        os.replace(tmp_path, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_text(path: str | Path, text: str, force: bool = False) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    with atomic_path(path, force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path: str | Path, data: bytes, force: bool = False) -> Path:
    """Atomically write ``data`` to ``path``."""
    with atomic_path(path, force) as tmp:
        tmp.write_bytes(data)
    return Path(path)
