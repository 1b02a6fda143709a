"""Saving figures: PNG and SVG with no timestamps, as files or as bytes a worker sends back."""

from __future__ import annotations

import io
from pathlib import Path

from workspace.runs.folder import write_file

from .style import setup

#: The formats every figure is saved in, and the metadata left out so that runs are byte-identical.
FORMATS = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}


def render(fig, fixed_layout: bool = False) -> dict[str, bytes]:
    """The figure's bytes per format (then closed); what a map-drawing worker returns.

    ``fixed_layout``: the figure places its axes itself, margins included, so
    it is saved as it is (a "tight" bounding box costs a second drawing).
    """
    plt = setup()
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # laid out once by tight_layout(), which leaves this engine behind: savefig would lay the figure out
        # again for each format (a pass of every text's layout) to no effect, so it goes without an engine
        # (setup's rc gives it none), saved as before: no "tight" box either way
        fig.set_layout_engine(None)
        fixed_layout = True
    # constrained layout already fits its figure; "tight" would lay it out twice
    tight = None if fixed_layout or fig.get_layout_engine() is not None else "tight"
    out = {}
    for ext, meta in FORMATS.items():
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, bbox_inches=tight, metadata=meta)
        out[ext] = buf.getvalue()
    plt.close(fig)
    return out


def render_job(job) -> dict[str, bytes]:
    """``(build, argument)`` -> the bytes of the figure ``build(argument)`` returns: a figure any executor
    draws (``build`` is a module-level function, so that a worker process can receive it)."""
    build, argument = job
    return render(build(argument))


def write_figure(images: dict[str, bytes], root: Path, stem: str, folder: str = "figures") -> None:
    """Write rendered figure bytes as ``root/<folder>/<stem>.<ext>`` (folder "": in root itself)."""
    for ext, data in images.items():
        write_file(Path(root) / folder / f"{stem}.{ext}", data)


def save(fig, root: Path, stem: str, folder: str = "figures") -> None:
    """PNG and SVG of a figure under ``root/<folder>/``."""
    write_figure(render(fig), root, stem, folder)
