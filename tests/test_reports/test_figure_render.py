"""reports.figures.render against matplotlib's own savefig: the same bytes for every kind of layout, a figure laid
out by tight_layout() saved without the extra pass savefig gives it (and without the user's autolayout)."""

import io

import numpy as np
import pytest

from reports.figures import FORMATS, render
from reports.style import setup


def _figure(layout: str):
    plt = setup()
    fig, axes = plt.subplots(1, 2, figsize=(6, 3), layout="constrained" if layout == "constrained" else None)
    for ax in axes:
        ax.plot(np.arange(5.0), np.arange(5.0) ** 2, label="a line")
        ax.set_ylabel("y [mm]")
        ax.set_title("a title")
        ax.legend(loc="best")
    fig.colorbar(axes[1].imshow(np.arange(12.0).reshape(3, 4)), ax=axes[1])
    if layout == "tight_layout":
        fig.tight_layout()
    return fig


def _savefig(fig, tight) -> dict:
    """Each format's bytes as savefig gives them, with render's metadata."""
    out = {}
    for ext, meta in FORMATS.items():
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, bbox_inches=tight, metadata=meta)
        out[ext] = buf.getvalue()
    return out


@pytest.mark.parametrize("layout", ["none", "tight_layout", "constrained"])
def test_render_gives_savefigs_bytes(layout):
    fig = _figure(layout)
    # what savefig makes of it: a "tight" box where the figure has no layout engine, else as it is
    want = _savefig(fig, "tight" if fig.get_layout_engine() is None else None)
    got = render(_figure(layout))
    assert set(got) == set(FORMATS) and all(len(v) > 1000 for v in got.values())
    for ext in FORMATS:
        assert got[ext] == want[ext], ext
    # a user's matplotlibrc that asks every figure for a layout engine changes none of ours
    plt = setup()
    with plt.rc_context({"figure.autolayout": True, "figure.constrained_layout.use": True}):
        assert render(_figure(layout)) == got
