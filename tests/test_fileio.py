"""Safe files (airfoil_tool.fileio): what may be replaced, missing folders, the machine's failures
as environment problems, and readers that refuse non-regular or oversized files unread."""

from __future__ import annotations

import errno
import os
import pathlib
import stat
import tempfile
import threading
import time
from pathlib import Path

import pytest

from conftest import DATA
from inproc import invoke

from airfoil_tool import fileio
from airfoil_tool.errors import EnvironmentProblem, InputError


def _listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


# ---- what may be replaced -------------------------------------------------------------------

def test_robust_force_never_replaces_a_device_a_fifo_or_a_link_to_one(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "null-link"
    link.symlink_to("/dev/null")
    for target in (Path("/dev/null"), fifo, link):
        with pytest.raises(InputError, match="only regular files are replaced"):
            fileio.write_text(target, "x", force=True)
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and link.is_symlink()
    assert _listing(tmp_path) == ["null-link", "pipe"]            # no temporary file left
    with pytest.raises(InputError, match="is a folder"):
        fileio.write_text(tmp_path, "x", force=True)


def test_robust_existing_file_needs_force_and_force_replaces_it(tmp_path):
    f = tmp_path / "o.txt"
    f.write_text("old")
    with pytest.raises(InputError, match="--force"):
        fileio.write_text(f, "new")
    assert f.read_text() == "old"
    fileio.write_text(f, "new", force=True)
    assert f.read_text() == "new" and _listing(tmp_path) == ["o.txt"]


def test_robust_dangling_symlink_is_refused_without_force_and_only_the_link_is_replaced(tmp_path):
    link = tmp_path / "o.dat"
    elsewhere = tmp_path / "elsewhere" / "victim.dat"
    (tmp_path / "elsewhere").mkdir()
    link.symlink_to(elsewhere)
    with pytest.raises(InputError, match="dangling symbolic link"):
        fileio.write_text(link, "x")
    assert link.is_symlink() and not elsewhere.exists()
    fileio.write_text(link, "x", force=True)
    assert not link.is_symlink() and link.read_text() == "x"
    assert not elsewhere.exists()                   # nothing written where the link pointed


def test_robust_missing_parent_folders_are_refused_not_created(tmp_path):
    target = tmp_path / "a" / "b" / "c" / "o.dat"
    with pytest.raises(InputError, match="does not exist") as e:
        fileio.write_text(target, "x")
    assert "a/b/c" in str(e.value)
    assert _listing(tmp_path) == []
    # a caller that owns the folder asks for it
    fileio.write_text(target, "x", make_parents=True)
    assert target.read_text() == "x"


def test_robust_missing_parent_through_the_cli_is_one_line_exit_2(tmp_path):
    r = invoke("blend", DATA / "coordinates" / "s1223.dat", DATA / "coordinates" / "sd7037.dat",
               "--ratio", "0.26", "-o", "a/b/c/o.dat", cwd=tmp_path)
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(err) == 1 and "does not exist" in err[0], r.stderr
    assert _listing(tmp_path) == []


# ---- the machine's failures -----------------------------------------------------------------

def test_robust_name_too_long_is_an_environment_problem_naming_the_reason(tmp_path):
    with pytest.raises(EnvironmentProblem, match="file name too long") as e:
        fileio.write_text(tmp_path / ("n" * 300 + ".txt"), "x")
    assert e.value.exit_code == 3 and "n" * 300 in str(e.value)
    assert _listing(tmp_path) == []
    # a name that fits (255 bytes) is written: the temporary name is not longer than it
    ok = tmp_path / ("m" * 251 + ".txt")
    fileio.write_text(ok, "x")
    assert ok.read_text() == "x" and _listing(tmp_path) == [ok.name]


def test_robust_disk_full_is_an_environment_problem_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    f = tmp_path / "o.txt"
    f.write_text("old")

    def full(self, data, *a, **kw):
        with open(self, "w") as fh:
            fh.write(data[: len(data) // 2])     # half written, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    with pytest.raises(EnvironmentProblem, match="no space left on the disk") as e:
        fileio.write_text(f, "new text " * 100, force=True)
    monkeypatch.undo()
    assert str(f) in str(e.value) and e.value.exit_code == 3
    assert f.read_text() == "old" and _listing(tmp_path) == ["o.txt"]


@pytest.mark.parametrize("code, words", [(errno.EROFS, "the file system is read-only"),
                                         (errno.EACCES, "permission denied"),
                                         (errno.EDQUOT, "disk quota exceeded")])
def test_robust_creating_the_temporary_file_fails_as_an_environment_problem(tmp_path, monkeypatch, code, words):
    def refuse(*a, **kw):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(EnvironmentProblem, match=words):
        fileio.write_bytes(tmp_path / "o.bin", b"x")
    assert _listing(tmp_path) == []


def test_robust_a_failing_writer_leaves_the_target_and_no_temporary_file(tmp_path):
    f = tmp_path / "o.txt"
    f.write_text("old")
    with pytest.raises(ZeroDivisionError):
        with fileio.atomic_path(f, force=True) as tmp:
            tmp.write_text("partial")
            1 / 0
    assert f.read_text() == "old" and _listing(tmp_path) == ["o.txt"]


def _unprivileged(fn) -> tuple[int, str]:
    """Run ``fn()`` as the unprivileged user ``nobody`` when this is root (chmod does not stop
    root), else directly. Returns (0, "") or (1, the error text)."""
    if os.geteuid() != 0:
        try:
            fn()
            return 0, ""
        except Exception as e:   # noqa: BLE001 - reported to the caller
            return 1, f"{type(e).__name__}: {e}"
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        code = 0
        try:
            os.close(r)
            os.setgid(65534)
            os.setuid(65534)
            try:
                fn()
            except Exception as e:  # noqa: BLE001
                os.write(w, f"{type(e).__name__}: {e}".encode())
                code = 1
        finally:
            os._exit(code)
    os.close(w)
    msg = b""
    while chunk := os.read(r, 4096):
        msg += chunk
    os.close(r)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), msg.decode()


@pytest.fixture
def read_only_folder():
    """A folder nobody but root may write (mode 0555) inside a folder everyone may enter."""
    base = Path(tempfile.mkdtemp(prefix="airfoil-ro-"))
    base.chmod(0o755)
    ro = base / "ro"
    ro.mkdir()
    (ro / "existing.txt").write_text("old")
    ro.chmod(0o555)
    yield ro
    ro.chmod(0o755)
    import shutil

    shutil.rmtree(base)


def test_robust_read_only_folder_is_an_environment_problem_naming_the_path(read_only_folder):
    ro = read_only_folder

    def write():
        fileio.write_text(ro / "new.txt", "x")

    code, msg = _unprivileged(write)
    assert code == 1 and msg.startswith("EnvironmentProblem") and "permission denied" in msg, msg
    assert str(ro / "new.txt") in msg
    assert _listing(ro) == ["existing.txt"]

    def replace():
        fileio.write_text(ro / "existing.txt", "new", force=True)

    code, msg = _unprivileged(replace)
    assert code == 1 and "permission denied" in msg
    assert (ro / "existing.txt").read_text() == "old" and _listing(ro) == ["existing.txt"]


def test_e2e_read_only_folder_through_the_cli_exits_3(read_only_folder):
    import shutil

    ro = read_only_folder
    # the unprivileged user may not read a checkout in a private folder: it gets copies of the
    # inputs, and the command's modules are loaded by a run of it first
    inputs = [shutil.copy(DATA / "coordinates" / n, ro.parent / n) for n in ("s1223.dat", "sd7037.dat")]
    warm = invoke("blend", *inputs, "--ratio", "0.26", "-o", ro.parent / "warm.dat")
    assert warm.returncode == 0, warm.stderr
    (ro.parent / "warm.dat").unlink()

    def run():
        r = invoke("blend", *inputs, "--ratio", "0.26", "-o", ro / "b.dat")
        if r.returncode != 3 or "permission denied" not in r.stderr:
            raise AssertionError(f"{r.returncode}: {r.stderr}")

    code, msg = _unprivileged(run)
    assert code == 0, msg
    assert _listing(ro) == ["existing.txt"]


# ---- reading --------------------------------------------------------------------------------

def _within(seconds: float, fn):
    """fn() run in a thread; fails (instead of hanging the suite) when it takes longer."""
    box: dict = {}

    def go():
        try:
            box["value"] = fn()
        except BaseException as e:  # noqa: BLE001 - re-raised below
            box["error"] = e

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"still running after {seconds} s"
    if "error" in box:
        raise box["error"]
    return box.get("value")


def test_robust_read_regular_refuses_fifo_and_devices_before_reading(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)             # no writer: a blocking open or read would never return
    for path, words in ((fifo, "FIFO"), (Path("/dev/zero"), "device"), (Path("/dev/null"), "device"),
                        (tmp_path, "folder")):
        t0 = time.monotonic()
        with pytest.raises(InputError, match=words) as e:
            _within(5, lambda: fileio.read_regular(path, 1000, "polar file"))
        assert str(path) in str(e.value) and time.monotonic() - t0 < 2


def test_robust_read_regular_refuses_files_beyond_the_cap_and_reads_the_cap(tmp_path):
    f = tmp_path / "big.txt"
    f.write_bytes(b"a" * 1001)
    with pytest.raises(InputError, match="1001 bytes is more than the 1000 bytes") as e:
        fileio.read_regular(f, 1000, "polar file")
    assert str(f) in str(e.value)
    f.write_bytes(b"b" * 1000)
    assert fileio.read_regular(f, 1000) == b"b" * 1000
    with pytest.raises(InputError, match="no such file"):
        fileio.read_regular(tmp_path / "missing.txt", 1000)
