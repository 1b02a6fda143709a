"""A small document model rendered twice: Markdown (figures as files) and self-contained HTML."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path


class Document:
    """Blocks of a report: headings, paragraphs, tables and figures, in order."""

    def __init__(self, title: str):
        self.title = title
        self.blocks: list[tuple] = []

    def h2(self, text):
        self.blocks.append(("h2", text))

    def p(self, text):
        self.blocks.append(("p", text))

    def table(self, header, rows):
        """A table; a cell that reads as "nan" (an undefined figure formatted anyway) is shown "-"."""
        self.blocks.append(("table", list(header), [[_cell(c) for c in r] for r in rows]))

    def figure(self, stem, caption, folder="figures"):
        """A figure saved as ``<folder>/<stem>.png`` (and .svg); folder "" is the report's own folder."""
        self.blocks.append(("fig", f"{folder}/{stem}" if folder else stem, caption))

    def markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for block in self.blocks:
            kind = block[0]
            if kind == "h2":
                out += [f"## {block[1]}", ""]
            elif kind == "p":
                out += [block[1], ""]
            elif kind == "table":
                header, rows = block[1], block[2]
                out.append("| " + " | ".join(header) + " |")
                out.append("|" + "---|" * len(header))
                out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
                out.append("")
            elif kind == "fig":
                out += [f"![{block[2]}]({block[1]}.png)", "", f"*{block[2]}*", ""]
        return "\n".join(out)

    def html(self, root: Path) -> str:
        """HTML with every figure embedded (base64 PNG): readable offline, one file."""
        css = (
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45;"
            "color:#222}table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
            "td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}th{background:#eee}"
            "figure{margin:1.5em 0}img{max-width:100%;height:auto}figcaption{font-style:italic;"
            "font-size:0.92em}code{background:#f3f3f3;padding:0 3px}"
        )
        out = [
            "<!DOCTYPE html>",
            '<html lang="en"><head><meta charset="utf-8">',
            f"<title>{html.escape(self.title)}</title><style>{css}</style></head><body>",
            f"<h1>{html.escape(self.title)}</h1>",
        ]
        for block in self.blocks:
            kind = block[0]
            if kind == "h2":
                out.append(f"<h2>{html.escape(block[1])}</h2>")
            elif kind == "p":
                out.append(f"<p>{_inline(block[1])}</p>")
            elif kind == "table":
                out.append("<table><tr>" + "".join(f"<th>{_inline(h)}</th>" for h in block[1]) + "</tr>")
                for r in block[2]:
                    out.append("<tr>" + "".join(_td(str(c)) for c in r) + "</tr>")
                out.append("</table>")
            elif kind == "fig":
                data = base64.b64encode((root / f"{block[1]}.png").read_bytes()).decode()
                out.append(
                    f'<figure><img alt="{html.escape(block[2])}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{_inline(block[2])}</figcaption></figure>"
                )
        out.append("</body></html>")
        return "\n".join(out)


def _td(text: str) -> str:
    """A table cell: words read from the left, figures (numbers with their units) line up on the right."""
    words = re.search(r"[A-Za-z_]{3,}", text) is not None
    return f'<td style="text-align:left">{_inline(text)}</td>' if words else f"<td>{_inline(text)}</td>"


def _cell(value):
    text = str(value)
    return "-" if text.strip().lower() in ("nan", "nan%") else value


def _inline(text: str) -> str:
    """Escape, then render `code` spans (the only inline markup the report uses)."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
