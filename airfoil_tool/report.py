"""Design report: Markdown and a self-contained HTML page (figures embedded as base64).

A report is a list of :class:`Section` objects, each holding paragraphs, tables (a list of
header/rows pairs) and figures (paths to PNG files written beside the report). The Markdown
links the figures by relative path; the HTML embeds them, so it can be mailed on its own.
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence


@dataclass
class Table:
    headers: Sequence[str]
    rows: Sequence[Sequence[Any]]
    caption: str = ""


@dataclass
class Section:
    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[tuple[Path, str]] = field(default_factory=list)   # (png path, caption)


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
            return f"{v:.4g}"
        return f"{v:.4g}" if abs(v) < 1000 else f"{v:.0f}"
    try:  # numpy scalars
        import numbers

        if isinstance(v, numbers.Real) and not isinstance(v, int):
            return _cell(float(v))
    except Exception:  # pragma: no cover
        pass
    return str(v)


def to_markdown(title: str, sections: list[Section], base: Path) -> str:
    out = [f"# {title}", ""]
    for s in sections:
        out += [f"## {s.title}", ""]
        for p in s.paragraphs:
            out += [p, ""]
        for t in s.tables:
            if t.caption:
                out += [f"*{t.caption}*", ""]
            out.append("| " + " | ".join(map(str, t.headers)) + " |")
            out.append("|" + "---|" * len(t.headers))
            for r in t.rows:
                out.append("| " + " | ".join(_cell(c).replace("|", "/") for c in r) + " |")
            out.append("")
        for path, cap in s.figures:
            p = Path(path).resolve()
            rel = p.relative_to(base) if base in p.parents else Path(p.name)
            out += [f"![{cap}]({rel.as_posix()})", "", f"*{cap}*", ""]
    return "\n".join(out)


def _md_inline(text: str) -> str:
    """Escape HTML and render `code` and **bold** spans."""
    import re

    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    return t


def to_html(title: str, sections: list[Section]) -> str:
    css = ("body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;"
           "color:#222}table{border-collapse:collapse;margin:.5em 0 1.5em;font-size:.9em}"
           "td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}th{background:#f3f3f3}"
           "td:first-child,th:first-child{text-align:left}img{max-width:100%;border:1px solid #eee}"
           "figcaption{font-size:.9em;color:#555;margin-bottom:1.5em}code{background:#f5f5f5;padding:0 .2em}")
    out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
           f"<style>{css}</style></head><body><h1>{html.escape(title)}</h1>"]
    out.append("<nav><ol>" + "".join(f"<li><a href='#s{i}'>{html.escape(s.title)}</a></li>"
                                     for i, s in enumerate(sections)) + "</ol></nav>")
    for i, s in enumerate(sections):
        out.append(f"<h2 id='s{i}'>{html.escape(s.title)}</h2>")
        for p in s.paragraphs:
            out.append(f"<p>{_md_inline(p)}</p>")
        for t in s.tables:
            out.append("<table>")
            if t.caption:
                out.append(f"<caption>{html.escape(t.caption)}</caption>")
            out.append("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in t.headers) + "</tr>")
            for r in t.rows:
                out.append("<tr>" + "".join(f"<td>{html.escape(_cell(c))}</td>" for c in r) + "</tr>")
            out.append("</table>")
        for path, cap in s.figures:
            p = Path(path)
            if not p.is_file():
                continue
            mime = "image/svg+xml" if p.suffix == ".svg" else "image/png"
            b64 = base64.b64encode(p.read_bytes()).decode("ascii")
            out.append(f"<figure><img alt='{html.escape(cap)}' src='data:{mime};base64,{b64}'>"
                       f"<figcaption>{html.escape(cap)}</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(out_dir: Path, title: str, sections: list[Section], force: bool = False) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out_dir`` (atomically); return both paths."""
    from airfoil_tool.fileio import write_text

    out_dir = Path(out_dir)
    md = write_text(out_dir / "report.md", to_markdown(title, sections, out_dir.resolve()), force=force)
    ht = write_text(out_dir / "report.html", to_html(title, sections), force=force)
    return md, ht
