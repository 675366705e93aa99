"""Process facts read from /proc for the signal tests: which children a process has, which still run."""

from __future__ import annotations

from pathlib import Path


def alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie waiting to be reaped does not run)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def children(pid: int) -> list[tuple[int, str]]:
    """(pid, command name) of every direct child of ``pid``."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                st = (d / "stat").read_text()
            except OSError:
                continue
            name, rest = st.split("(", 1)[1].rsplit(")", 1)
            if int(rest.split()[1]) == pid:
                out.append((int(d.name), name))
    return out
