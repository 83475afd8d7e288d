"""A small document model rendered to Markdown and to self-contained HTML
(figures embedded as base64 PNG), and how a number is written in its
tables (:func:`fmt`)."""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass


@dataclass
class FigureEntry:
    name: str  # file name in OUT/figures
    caption: str
    png: bytes


class Document:
    def __init__(self):
        self.blocks: list[tuple] = []

    def h(self, level: int, text: str):
        self.blocks.append(("h", level, text))

    def p(self, text: str):
        self.blocks.append(("p", text))

    def items(self, items: list[str]):
        if items:
            self.blocks.append(("list", items))

    def table(self, headers: list[str], rows: list[list[str]]):
        self.blocks.append(("table", headers, rows))

    def code(self, text: str, lang: str = ""):
        self.blocks.append(("code", text, lang))

    def links(self, links: list[tuple[str, str]]):
        """(text, relative href) pairs, as a list of links."""
        if links:
            self.blocks.append(("links", links))

    def figure(self, entry: FigureEntry):
        self.blocks.append(("fig", entry))

    def begin_collapsed(self, summary: str):
        """Start a part shown folded (HTML ``<details>``) under the one
        line ``summary``; :meth:`end_collapsed` ends it."""
        self.blocks.append(("details", summary))

    def end_collapsed(self):
        self.blocks.append(("/details",))

    def markdown(self) -> str:
        out = []
        for block in self.blocks:
            kind = block[0]
            if kind == "h":
                out.append("#" * block[1] + " " + block[2])
            elif kind == "p":
                out.append(block[1])
            elif kind == "list":
                out.append("\n".join(f"- {item}" for item in block[1]))
            elif kind == "table":

                def row(cells):
                    return (
                        "| "
                        + " | ".join(
                            str(c).replace("|", "\\|").replace("\n", " ")
                            for c in cells
                        )
                        + " |"
                    )

                lines = [
                    row(block[1]),
                    "|" + "|".join("---" for _ in block[1]) + "|",
                ]
                lines += [row(r) for r in block[2]]
                out.append("\n".join(lines))
            elif kind == "code":
                out.append(f"```{block[2]}\n{block[1].rstrip()}\n```")
            elif kind == "links":
                out.append(
                    "\n".join(f"- [{text}]({href})" for text, href in block[1])
                )
            elif kind == "fig":
                entry = block[1]
                out.append(
                    f"![{entry.caption}](figures/{entry.name})\n\n"
                    f"*{entry.caption}*"
                )
            elif kind == "details":
                summary = html.escape(block[1])
                out.append(f"<details><summary>{summary}</summary>")
            elif kind == "/details":
                out.append("</details>")
        return "\n\n".join(out) + "\n"

    def html(self, title: str) -> str:
        esc = html.escape
        body = []
        for block in self.blocks:
            kind = block[0]
            if kind == "h":
                body.append(f"<h{block[1]}>{esc(block[2])}</h{block[1]}>")
            elif kind == "p":
                body.append(f"<p>{esc(block[1])}</p>")
            elif kind == "list":
                body.append(
                    "<ul>"
                    + "".join(f"<li>{esc(i)}</li>" for i in block[1])
                    + "</ul>"
                )
            elif kind == "table":
                head = "".join(f"<th>{esc(str(c))}</th>" for c in block[1])
                rows = "".join(
                    "<tr>"
                    + "".join(f"<td>{esc(str(c))}</td>" for c in r)
                    + "</tr>"
                    for r in block[2]
                )
                body.append(
                    f"<table><thead><tr>{head}</tr></thead>"
                    f"<tbody>{rows}</tbody></table>"
                )
            elif kind == "code":
                body.append(
                    f"<pre><code>{esc(block[1].rstrip())}</code></pre>"
                )
            elif kind == "links":
                body.append(
                    "<ul>"
                    + "".join(
                        f'<li><a href="{esc(href)}">{esc(text)}</a></li>'
                        for text, href in block[1]
                    )
                    + "</ul>"
                )
            elif kind == "fig":
                entry = block[1]
                data = base64.b64encode(entry.png).decode("ascii")
                body.append(
                    f'<figure><img alt="{esc(entry.caption)}" '
                    f'src="data:image/png;base64,{data}">'
                    f"<figcaption>{esc(entry.caption)}</figcaption>"
                    "</figure>"
                )
            elif kind == "details":
                body.append(f"<details><summary>{esc(block[1])}</summary>")
            elif kind == "/details":
                body.append("</details>")
        style = (
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;"
            "padding:0 1em;color:#222;line-height:1.45}"
            # a table never wider than the page: long cells (run ids)
            # break anywhere rather than push it past the margin
            "table{border-collapse:collapse;margin:1em 0;font-size:90%;"
            "max-width:100%}"
            "th,td{border:1px solid #bbb;padding:3px 8px;text-align:right;"
            "overflow-wrap:anywhere}"
            "th{background:#eee}td:first-child,th:first-child"
            "{text-align:left}"
            "pre{background:#f5f5f5;padding:.8em;overflow-x:auto}"
            "figure{margin:1.5em 0}img{max-width:100%}"
            "figcaption{font-size:90%;color:#444}"
            "summary{cursor:pointer;font-weight:bold;margin:1em 0}"
        )
        return (
            '<!DOCTYPE html>\n<html lang="en"><head>'
            '<meta charset="utf-8">'
            f"<title>{esc(title)}</title><style>{style}</style></head>"
            "<body>\n" + "\n".join(body) + "\n</body></html>\n"
        )


def fmt(value: float | None, unit_hint: str = "") -> str:
    """A number for a table: thousands with separators, small with 3
    significant digits; None -> em dash."""
    if value is None or (
        isinstance(value, float) and not math.isfinite(value)
    ):
        return "—" if value is None else str(value)
    a = abs(value)
    if a >= 1000:
        return f"{value:,.0f}"
    if a >= 100:
        return f"{value:.1f}"
    if a >= 1:
        return f"{value:.2f}"
    if a == 0:
        return "0"
    return f"{value:.3g}"
