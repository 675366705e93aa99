"""Safe files: reading only regular files of bounded size, writing through a temporary file.

Writing (:func:`atomic_path`, :func:`write_text`, :func:`write_bytes`, used by every writer):

* the data goes to a temporary file in the target's folder, which is renamed onto the target
  only when the writer finished; on any failure the temporary file is removed and the target is
  left as it was, so a partial file is never left behind;
* only regular files are ever replaced, and only with ``force``: a folder, a device, a FIFO or a
  socket at the target (or a symbolic link to one) is refused even with ``force``; an existing
  regular file, or a symbolic link whose target does not exist (a dangling link), is refused
  without ``force`` (:func:`check_writable`);
* a missing parent folder is refused (no silent ``mkdir -p``) unless the caller owns the
  folder it writes into and asks for it with ``make_parents=True``;
* an ``OSError`` of the machine (read-only folder or file system, disk full, name too long,
  permission denied, quota) becomes an :class:`~airfoil_tool.errors.EnvironmentProblem` that
  names the path and the reason in plain words (:func:`os_problem`).

Reading (:func:`read_regular`): a file is opened without blocking, checked to be a regular file
(not a FIFO, a device such as ``/dev/zero``, or a socket) and at most ``max_bytes`` long before
a byte of it is read, so no input can block the reader or exhaust memory.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from pathlib import Path
from typing import Iterator

from airfoil_tool.errors import EnvironmentProblem, InputError

#: plain words for the errno values a user can do something about
_REASONS = {
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.EROFS: "the file system is read-only",
    errno.ENOSPC: "no space left on the disk",
    errno.ENAMETOOLONG: "file name too long (at most 255 bytes per name)",
    errno.ENOENT: "a folder on the path does not exist",
    errno.ENOTDIR: "a part of the path is not a folder",
    errno.EISDIR: "is a folder",
    errno.EMFILE: "too many open files",
    errno.ELOOP: "too many levels of symbolic links",
    errno.EIO: "input/output error of the disk",
    errno.EFBIG: "file too large for the file system",
}
if hasattr(errno, "EDQUOT"):
    _REASONS[errno.EDQUOT] = "disk quota exceeded"


def os_reason(e: OSError) -> str:
    """The plain-words reason of an OSError (``"no space left on the disk"``)."""
    return _REASONS.get(e.errno, (e.strerror or str(e)).lower() if e.errno else str(e))


def os_problem(e: OSError, path: str | os.PathLike, doing: str = "cannot write") -> EnvironmentProblem:
    """The :class:`EnvironmentProblem` of an OSError met while writing (or reading) ``path``."""
    return EnvironmentProblem(f"{doing}: {os_reason(e)}", path=path)


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


# --------------------------------------------------------------------------- reading


def read_regular(path: str | os.PathLike, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of the regular file ``path``, refused before reading when it is not one.

    The file is opened with ``O_NONBLOCK`` (a FIFO cannot block the open) and checked with
    ``fstat`` on the open descriptor: a folder, FIFO, device or socket is an
    :class:`InputError`, and so is a file longer than ``max_bytes`` (the message names the file
    and the cap). A missing file is an InputError; a permission or disk error an
    :class:`EnvironmentProblem`. ``what`` names the kind of file in messages (``"polar file"``).
    """
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputError("no such file", path=p) from None
    except IsADirectoryError:
        raise InputError(f"is a folder, not a {what}", path=p) from None
    except OSError as e:
        raise os_problem(e, p, "cannot read") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"is {_kind(st.st_mode)}, not a {what}; only regular files are read",
                             path=p)
        if st.st_size > max_bytes:
            raise InputError(f"{st.st_size} bytes is more than the {max_bytes} bytes a {what} "
                             "may hold", path=p)
        chunks, left = [], max_bytes + 1
        while left > 0:
            b = os.read(fd, min(left, 1 << 20))
            if not b:
                break
            chunks.append(b)
            left -= len(b)
        data = b"".join(chunks)
        if len(data) > max_bytes:   # grew while being read
            raise InputError(f"more than the {max_bytes} bytes a {what} may hold", path=p)
        return data
    except OSError as e:
        raise os_problem(e, p, "cannot read") from None
    finally:
        os.close(fd)


# --------------------------------------------------------------------------- writing


def check_writable(path: str | os.PathLike, force: bool = False, *, option: str | None = None) -> Path:
    """``path`` as a Path if a file may be written there, else a one-line InputError naming it.

    Refused always: a folder, a device, a FIFO, a socket, or a symbolic link to one of these.
    Refused without ``force``: an existing regular file (or a link to one), and a dangling
    symbolic link. A parent that exists but is not a folder is refused. A missing parent folder
    is left to the writer (:func:`atomic_path` refuses it unless its caller creates it).
    ``option`` is accepted for callers that name the option themselves.
    """
    p = Path(path)
    try:
        lst = os.lstat(p)
    except FileNotFoundError:
        lst = None
    except OSError as e:
        if e.errno == errno.ENOTDIR:
            raise InputError("a part of the path is a file, not a folder", path=p) from None
        raise os_problem(e, p, "cannot check") from None
    if lst is None:
        parent = p.parent if str(p.parent) else Path(".")
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{parent} is not a folder", path=p)
        return p
    mode = lst.st_mode
    if stat.S_ISLNK(mode):
        try:
            mode = os.stat(p).st_mode
        except FileNotFoundError:
            if not force:
                raise InputError("is a dangling symbolic link; use --force to replace the link",
                                 path=p) from None
            return p
        except OSError as e:
            raise os_problem(e, p, "cannot check") from None
    if stat.S_ISDIR(mode):
        raise InputError("is a folder, not a file", path=p)
    if not stat.S_ISREG(mode):
        raise InputError(f"is {_kind(mode)}; only regular files are replaced, even with --force",
                         path=p)
    if not force:
        raise InputError("exists; use --force to overwrite it", path=p)
    return p


def _temp_name_parts(p: Path) -> tuple[str, str]:
    """(prefix, suffix) of the temporary file of ``p``: short enough that the temporary name
    stays within 255 bytes whenever the target's name does, and with the target's suffix (so
    writers that dispatch on the extension, like trimesh or matplotlib, see the right one)."""
    suffix = p.suffix if 0 < len(p.suffix.encode()) <= 16 else ".tmp"
    stem = p.name[: -len(p.suffix)] if p.suffix else p.name
    stem = stem.encode()[:40].decode(errors="ignore")
    return f".{stem}.", suffix


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, force: bool = False, *,
                make_parents: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    ``path`` must pass :func:`check_writable` (checked before and again right before the
    rename). Its folder must exist, unless ``make_parents`` (for a caller that writes into a
    folder it owns, like the polar store): then missing folders are created. On any exception
    the temporary file is removed and ``path`` is left untouched; an ``OSError`` (creating,
    writing or renaming) is raised as :class:`EnvironmentProblem` naming ``path``.
    """
    p = check_writable(path, force)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        if not make_parents:
            raise InputError(f"folder {parent} does not exist (create it first)", path=p)
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise os_problem(e, parent, "cannot create the folder") from None
    prefix, suffix = _temp_name_parts(p)
    try:
        fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=parent)
    except OSError as e:
        raise os_problem(e, p) from None
    tmp_path = Path(tmp)
    try:
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        yield tmp_path
        check_writable(p, force)
        os.replace(tmp_path, p)
    except OSError as e:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise os_problem(e, p) from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


def write_text(path: str | os.PathLike, text: str, force: bool = False, *,
               make_parents: bool = False) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path`` (see :func:`atomic_path`)."""
    with atomic_path(path, force, make_parents=make_parents) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path: str | os.PathLike, data: bytes, force: bool = False, *,
                make_parents: bool = False) -> Path:
    """Atomically write ``data`` to ``path`` (see :func:`atomic_path`)."""
    with atomic_path(path, force, make_parents=make_parents) as tmp:
        tmp.write_bytes(data)
    return Path(path)


# -- folders owned by a running process (temporary run and scratch folders) ----------------------

#: the file in an owned folder that names the owner's pid
OWNER_MARKER = ".airfoil-owner"
#: an owned folder whose owner is gone is removed once it has not changed for this long [s]
STALE_AFTER_S = 300.0


def pid_alive(pid: int) -> bool:
    """True while process ``pid`` runs (or cannot be signalled by this user)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def make_owned_dir(prefix: str, parent: str | os.PathLike | None = None) -> Path:
    """A fresh folder ``<parent>/<prefix>XXXX`` marked with this process's pid (:data:`OWNER_MARKER`),
    so that :func:`clean_stale_owned_dirs` can remove it if the process is killed."""
    import shutil
    import tempfile

    tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
    try:
        (tmp / OWNER_MARKER).write_text(f"{os.getpid()}\n")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return tmp


def clean_stale_owned_dirs(parent: str | os.PathLike, prefix: str, *,
                           stale_after_s: float = STALE_AFTER_S) -> list[Path]:
    """Remove the folders ``<parent>/<prefix>*`` left by processes that are gone (killed with SIGKILL).

    A folder is removed when it belongs to this user, holds an :data:`OWNER_MARKER` naming a pid that
    no longer runs, and neither the folder nor the marker changed for ``stale_after_s`` seconds.
    Folders without a marker (not ours) are never touched. Returns the folders removed.
    """
    import shutil
    import time

    base = Path(parent)
    now = time.time()
    removed = []
    try:
        names = [n for n in os.listdir(base) if n.startswith(prefix)]
    except OSError:
        return removed
    for n in names:
        d = base / n
        try:
            st = os.lstat(d)
            if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
                continue
            mst = os.lstat(d / OWNER_MARKER)
            if not stat.S_ISREG(mst.st_mode) or mst.st_size > 64:
                continue
            pid = int((d / OWNER_MARKER).read_text().strip())
        except (OSError, ValueError):
            continue
        if pid_alive(pid) or now - max(st.st_mtime, mst.st_mtime) < stale_after_s:
            continue
        shutil.rmtree(d, ignore_errors=True)
        if not d.exists():
            removed.append(d)
    return removed


@contextlib.contextmanager
def all_or_none(*paths):
    """Outputs of one command, written all or none: the files among ``paths`` (None skipped) that did
    not exist when the block began are removed again when it fails; files that existed (replaced
    with ``--force``) are left as they are."""
    before = {Path(p): os.path.lexists(p) for p in paths if p is not None}
    try:
        yield
    except BaseException:
        for p, existed in before.items():
            if not existed and p.is_file():
                p.unlink(missing_ok=True)
        raise
