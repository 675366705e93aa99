"""Design report: Markdown and a self-contained HTML page (figures embedded as base64).

A report is a list of :class:`Section` objects, each holding paragraphs, tables and figures
(:class:`Figure`: a PNG or SVG file written beside the report, its caption, and whether it takes
the page's full width). The Markdown links the figures by their path relative to the report; the
HTML embeds them, so it can be mailed on its own. The HTML lays figures out two to a row (wide
ones alone), lets wide tables scroll sideways, and marks verdict cells (``pass``/``reproduced``
green, ``FAIL``/``differs`` amber).
"""

from __future__ import annotations

import base64
import html
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from airfoil_tool.numfmt import ZERO_TOL, clean_exponent


@dataclass
class Table:
    headers: Sequence[str]
    rows: Sequence[Sequence[Any]]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """A figure file of a section: ``path``, ``caption``, and ``wide`` for the full page width."""

    path: Path
    caption: str
    wide: bool = False


@dataclass
class Section:
    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list = field(default_factory=list)   # Figure, or (path, caption)

    def figure_list(self) -> list[Figure]:
        return [f if isinstance(f, Figure) else Figure(Path(f[0]), f[1]) for f in self.figures]


def _cell(v: Any) -> str:
    """One table cell: 4 significant figures, whole numbers from 1000 whole, round-off as 0,
    missing as ``-``, booleans as yes/no."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    try:
        import numbers

        if isinstance(v, numbers.Integral):
            return str(int(v))
        if isinstance(v, numbers.Real):
            v = float(v)
    except Exception:  # pragma: no cover
        pass
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        if abs(v) < ZERO_TOL:
            return "0"
        if abs(v) >= 1000:
            return f"{v:.0f}" if abs(v) < 1e7 else clean_exponent(f"{v:.4g}")
        if abs(v) < 1e-3:
            return clean_exponent(f"{v:.3g}")
        return f"{v:.4g}"
    return str(v)


def _relative(path: Path, base: Path) -> Path:
    p = Path(path).resolve()
    return p.relative_to(base) if base in p.parents else Path(p.name)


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
        for f in s.figure_list():
            rel = _relative(f.path, base)
            out += [f"![{f.caption}]({rel.as_posix()})", "", f"*{f.caption}*", ""]
    return "\n".join(out)


def _md_inline(text: str) -> str:
    """Escape HTML and render `code` and **bold** spans."""
    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    return t


_GOOD = {"pass", "reproduced", "kept", "converged"}
_BAD = {"FAIL", "differs", "not converged"}

_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1320px;margin:1.5em auto;
 padding:0 1.2em;color:#222;line-height:1.45}
h1{margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ddd;padding-bottom:.2em}
nav ol{columns:3;font-size:.92em}
p{max-width:74em}
.tw{overflow-x:auto;margin:.5em 0 1.2em}
table{border-collapse:collapse;font-size:.86em}
caption{caption-side:top;text-align:left;font-style:italic;color:#555;padding-bottom:.3em}
td,th{border:1px solid #ccc;padding:.22em .55em;text-align:right;vertical-align:top}
th{background:#f3f3f3}
td:first-child,th:first-child{text-align:left}
td.txt{text-align:left;max-width:40em}
td.good{background:#e6f4e6;color:#185c18}td.bad{background:#fdf0d8;color:#8a4b00;font-weight:600}
.figs{display:grid;grid-template-columns:repeat(2,minmax(0,1fr));gap:1em;margin:1em 0}
figure{margin:0}figure.wide{grid-column:1/-1}figure.single{grid-column:1/-1;max-width:62%}
figure.single.tall{max-width:46%}
img{display:block;max-width:100%;height:auto;border:1px solid #eee;margin:0 auto}
figcaption{font-size:.88em;color:#555;margin-top:.3em}
code{background:#f5f5f5;padding:0 .2em}
"""


_NUMBER = re.compile(r"^[-+]?(?:\d[\d.]*(?:e-?\d+)?|\d+k)\s?%?$")


def _td(text: str) -> str:
    """A cell: verdicts coloured, numbers right-aligned, text left-aligned."""
    if text in _GOOD:
        cls = "good"
    elif text in _BAD:
        cls = "bad"
    elif text == "-" or _NUMBER.match(text):
        cls = ""
    else:
        cls = "txt"
    return f"<td class='{cls}'>{html.escape(text)}</td>" if cls else f"<td>{html.escape(text)}</td>"


def _is_tall(path: Path) -> bool:
    """A PNG taller than 0.8 of its width (its size from the IHDR header)."""
    head = Path(path).read_bytes()[:24]
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n":
        return False
    w, h = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    return w > 0 and h > 0.8 * w


def to_html(title: str, sections: list[Section]) -> str:
    out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
           "<meta name='viewport' content='width=device-width, initial-scale=1'>"
           f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    out.append("<nav><ol>" + "".join(f"<li><a href='#s{i}'>{html.escape(s.title)}</a></li>"
                                     for i, s in enumerate(sections)) + "</ol></nav>")
    for i, s in enumerate(sections):
        out.append(f"<h2 id='s{i}'>{html.escape(s.title)}</h2>")
        for p in s.paragraphs:
            out.append(f"<p>{_md_inline(p)}</p>")
        for t in s.tables:
            out.append("<div class='tw'><table>")
            if t.caption:
                out.append(f"<caption>{html.escape(t.caption)}</caption>")
            out.append("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in t.headers) + "</tr>")
            for r in t.rows:
                out.append("<tr>" + "".join(_td(_cell(c)) for c in r) + "</tr>")
            out.append("</table></div>")
        figs = [f for f in s.figure_list() if Path(f.path).is_file()]
        if figs:
            out.append("<div class='figs'>")
            for f in figs:
                p = Path(f.path)
                mime = "image/svg+xml" if p.suffix == ".svg" else "image/png"
                b64 = base64.b64encode(p.read_bytes()).decode("ascii")
                cls = "wide" if f.wide else "single" if len(figs) == 1 else ""
                if cls != "wide" and _is_tall(p):
                    cls += " tall"
                wide = f" class='{cls.strip()}'" if cls else ""
                out.append(f"<figure{wide}><img alt='{html.escape(f.caption)}' src='data:{mime};base64,{b64}'>"
                           f"<figcaption>{html.escape(f.caption)}</figcaption></figure>")
            out.append("</div>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(out_dir: Path, title: str, sections: list[Section], force: bool = False) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out_dir`` (atomically); return both paths."""
    from airfoil_tool.fileio import write_text

    out_dir = Path(out_dir)
    md = write_text(out_dir / "report.md", to_markdown(title, sections, out_dir.resolve()), force=force)
    ht = write_text(out_dir / "report.html", to_html(title, sections), force=force)
    return md, ht
