"""Report rendering: tables and figures survive into Markdown and self-contained HTML."""

import base64

from airfoil_tool.report import Section, Table, to_html, to_markdown, write_report

PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")


def test_invariant_html_embeds_figure_bytes_and_md_links_it(tmp_path):
    fig = tmp_path / "f.png"
    fig.write_bytes(PNG)
    s = [Section("Planform", ["V = omega*r"], [Table(["r_m", "V_m_s"], [[0.4, 3.708]])], [(fig, "drawing")])]
    md = to_markdown("T", s, tmp_path.resolve())
    assert "| r_m | V_m_s |" in md and "| 0.4 | 3.708 |" in md and "](f.png)" in md
    h = to_html("T", s)
    assert base64.b64encode(PNG).decode() in h        # self-contained: the image bytes are inside
    assert "<td>3.708</td>" in h


def test_robust_html_escapes_text(tmp_path):
    h = to_html("<x>", [Section("a<b", ["1 < 2 & `code`"])])
    assert "<x>" not in h.split("<body>")[1] and "&lt;b" in h and "<code>code</code>" in h


def test_e2e_write_report_writes_both(tmp_path):
    md, ht = write_report(tmp_path, "T", [Section("S", ["p"])])
    assert md.read_text().startswith("# T") and ht.read_text().startswith("<!DOCTYPE html>")


def test_invariant_atomic_write_gives_usual_file_mode_and_refuses_overwrite(tmp_path):
    import os

    import pytest

    from airfoil_tool.errors import InputError
    from airfoil_tool.fileio import write_text

    umask = os.umask(0o022)
    try:
        p = write_text(tmp_path / "a.txt", "x")
        assert (p.stat().st_mode & 0o777) == 0o644
        with pytest.raises(InputError):
            write_text(p, "y")
        assert p.read_text() == "x"
        write_text(p, "y", force=True)
        assert p.read_text() == "y" and len(list(tmp_path.iterdir())) == 1
    finally:
        os.umask(umask)


def test_robust_relative_output_folder_links_figures_relative(tmp_path, monkeypatch):
    # `airfoil design --out d` from another folder: figure paths are relative to the cwd
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "d"
    out.mkdir()
    (out / "f.png").write_bytes(PNG)
    md = to_markdown("T", [Section("S", figures=[(__import__("pathlib").Path("d/f.png"), "cap")])], out.resolve())
    assert "](f.png)" in md
