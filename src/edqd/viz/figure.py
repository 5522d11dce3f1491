"""The one writer of figures: rendered whole in memory, then written atomically, with no date or version in them.

A killed job leaves no finished-looking file (``edqd._io.atomic_write_bytes``). A PDF carries no creation
date and a PNG no software tag, so the same picture gives the same bytes (tests and the workflow's
byte-identity checks compare files); an SVG carries no date (its element ids still vary, matplotlib's
``svg.hashsalt``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Mapping
from io import BytesIO
from pathlib import Path

from matplotlib.figure import Figure

from edqd._io import atomic_write_bytes

log = logging.getLogger("edqd.viz")

_METADATA = {".pdf": {"CreationDate": None}, ".svg": {"Date": None}}
"""Per format, the metadata that would change from one save to the next (the rest: PNG's software tag)."""


def save_figure(fig: Figure, path: Path | str, dpi: int) -> None:
    """Write ``fig`` to ``path`` in the format of its suffix (.png, .pdf, .svg), atomically; folders are created."""
    path = Path(path)
    suffix = path.suffix.lower()
    buf = BytesIO()
    fig.savefig(buf, format=suffix.lstrip("."), dpi=dpi, metadata=_METADATA.get(suffix, {"Software": None}))
    atomic_write_bytes(path, buf.getvalue())


def save_figures(paths: Iterable[Path | str], draw: Callable[[str], Figure], dpi: int,
                 style: Mapping[str, object] | None = None) -> None:
    """Save ``draw(stem)`` to each path, under ``style`` (rcParams), a fresh figure per file, closed after.

    The battery's figures are written here. A figure drawn afresh for each
    file keeps a file's bytes independent of the other formats asked for: saving one figure as PNG and then
    as PDF gives another PDF than saving it as PDF alone (the first save runs the layout at the PNG's dpi).
    The caller checks the names first.
    """
    import matplotlib.pyplot as plt

    for p in map(Path, paths):
        with plt.rc_context(dict(style or {})):
            fig = draw(p.stem)
            save_figure(fig, p, dpi)
            plt.close(fig)
        log.debug("figure %s: %s", p.stem, p)


__all__ = ["save_figure", "save_figures"]
