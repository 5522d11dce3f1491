"""The one writer of figures: rendered whole in memory, then written atomically, with no date or version in them.

A killed job leaves no finished-looking file (``edqd._io.atomic_write_bytes``). A PDF carries no creation
date and a PNG no software tag, so the same picture gives the same bytes (tests and the workflow's
byte-identity checks compare files); an SVG carries no date (its element ids still vary, matplotlib's
``svg.hashsalt``).
"""

from __future__ import annotations

from io import BytesIO
from pathlib import Path

from matplotlib.figure import Figure

from edqd._io import atomic_write_bytes

_METADATA = {".pdf": {"CreationDate": None}, ".svg": {"Date": None}}
"""Per format, the metadata that would change from one save to the next (the rest: PNG's software tag)."""


def save_figure(fig: Figure, path: Path | str, dpi: int) -> None:
    """Write ``fig`` to ``path`` in the format of its suffix (.png, .pdf, .svg), atomically; folders are created."""
    path = Path(path)
    suffix = path.suffix.lower()
    buf = BytesIO()
    fig.savefig(buf, format=suffix.lstrip("."), dpi=dpi, metadata=_METADATA.get(suffix, {"Software": None}))
    atomic_write_bytes(path, buf.getvalue())


__all__ = ["save_figure"]
