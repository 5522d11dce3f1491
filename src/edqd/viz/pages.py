"""The one kit of the pages the workflow writes: HTML documents and the SVG that carries a GIF.

Every hand-built page of the package is made here, so their look and their escaping are in one place:
:func:`page` (the tables, the battery's summary, the fidelity ablation: one title, one stylesheet),
:func:`config_page` (the resolved config for the report) and :func:`gif_svg` (an animation as an image
that Snakemake's report shows). The content of a page (its tables, its paragraphs) is its module's.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

CSS = """<style>
body { font-family: Helvetica, Arial, sans-serif; font-size: 14px; color: #222; margin: 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1em 0; }
th, td { padding: 4px 10px; border-bottom: 1px solid #ddd; text-align: left; vertical-align: top; }
thead th { border-bottom: 2px solid #444; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.detail { color: #666; font-size: 11px; }
.sig { font-weight: bold; }
.no { color: #b00; font-weight: bold; }
caption { caption-side: bottom; text-align: left; color: #444; font-size: 12px; padding-top: 6px; }
h3 { margin-bottom: 0.2em; }
</style>"""
"""The stylesheet of :func:`page`: tables with their captions below, significant p-values bold."""


def page(title: str, body: str) -> str:
    """A whole HTML document: ``title`` as its title and heading, then ``body`` (HTML, not escaped)."""
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>\n{CSS}"
            f"</head><body>\n<h3>{html.escape(title)}</h3>\n{body}\n</body></html>\n")


def config_page(config_yaml: str, preset: str) -> str:
    """The page of the resolved config (``edqd config-report``): what the run's preset and overrides made."""
    return ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Configuration</title></head>"
            "<body style=\"font-family: Helvetica, Arial, sans-serif; font-size: 14px\">"
            "<h3>The configuration of this workflow run</h3><p>config.yaml with the preset "
            f"<b>{html.escape(preset)}</b> and any --config values applied, "
            "and the schema's defaults filled in (workflow/schemas/config.schema.yaml).</p>"
            f"<pre style=\"font-size: 12px\">{html.escape(config_yaml)}</pre></body></html>\n")


def gif_svg(path: Path | str) -> str:
    """A self-contained SVG showing the GIF at ``path``, for Snakemake's report.

    The report shows no GIF by itself (only PNG, JPEG and SVG as images), and an HTML page holding the
    GIF reaches it as an iframe whose data: URL is longer than Chromium accepts (2 MB) for a full-size
    lifetime. An image's data: URL has no such limit, and an animated GIF inside an SVG plays when the
    SVG is shown as an image, in the report and in any browser.
    """
    path = Path(path)
    data = path.read_bytes()
    if path.suffix.lower() != ".gif" or data[:6] not in (b"GIF87a", b"GIF89a"):
        raise ValueError(f"--svg: needs a .gif animation, got {path.name}")
    width, height = int.from_bytes(data[6:8], "little"), int.from_bytes(data[8:10], "little")
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'viewBox="0 0 {width} {height}"><title>{html.escape(path.stem)}</title>'
            f'<image width="{width}" height="{height}" href="data:image/gif;base64,'
            f'{base64.b64encode(data).decode()}"/></svg>\n')


__all__ = ["CSS", "config_page", "gif_svg", "page"]
