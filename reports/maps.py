"""z-slice maps of the indices (the paper's Figs. 7-9)."""

from __future__ import annotations

import textwrap

import numpy as np

from workspace.units import to_degrees

from .figure_file import is_marked, save_marked
from .style import CMAP, ENDS, INDEX_INFO, colour_extend, colour_range, setup

#: The white veil over the values outside the collision-free workspace (0: none, 1: blank).
DIM = 0.6


def plot_slice(sl: dict, name: str, ax=None, vmin=None, vmax=None, log=False, colorbar=True):
    """One index on one slice: values on the theoretical workspace, the collision-free boundary.

    Parameters
    ----------
    sl : dict, one of :func:`reports.slices.compute_slices`
    name : index name (see INDEX_INFO)
    ax : matplotlib Axes or None
    vmin, vmax, log : colour scale (default: :func:`reports.style.colour_range` of this slice)

    Returns
    -------
    (ax, image)
    """
    plt = setup()
    from matplotlib.colors import LogNorm, Normalize

    if ax is None:
        _, ax = plt.subplots(figsize=(5.2, 4.4))
    values = np.where(sl["theoretical"], sl[name], np.nan)
    if vmin is None:
        vmin, vmax, log = colour_range(values, name)
    norm = LogNorm(vmin, vmax) if log else Normalize(vmin, vmax)
    cmap = plt.get_cmap(CMAP).with_extremes(bad="white")  # unreachable and singular points stay blank
    x, y = sl["x"], sl["y"]
    step = x[1] - x[0] if len(x) > 1 else 1.0
    extent = (x[0] - step / 2, x[-1] + step / 2, y[0] - step / 2, y[-1] + step / 2)
    im = ax.imshow(
        np.ma.masked_invalid(values),
        origin="lower",
        extent=extent,
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        interpolation_stage="rgba",
    )
    # outside the collision-free workspace the values are dimmed, not drawn like the usable inside
    outside = sl["theoretical"] & ~sl["collision_free"]
    if outside.any():
        veil = np.zeros(outside.shape + (4,))
        veil[outside] = (1.0, 1.0, 1.0, DIM)
        ax.imshow(veil, origin="lower", extent=extent, interpolation="nearest")
    free = sl["collision_free"].astype(float)
    if 0 < free.sum() < free.size:
        ax.contour(x, y, free, levels=[0.5], colors="k", linewidths=1.0)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    turned = f", α = {to_degrees(sl['alpha']):g}°" if sl.get("turns", True) else ""  # a delta3 does not turn
    ax.set_title(f"z = {sl['z']:g} mm{turned}")
    if colorbar:
        label, unit = INDEX_INFO[name]
        ends = f"\n({ENDS[name]})" if name in ENDS else ""
        ax.figure.colorbar(im, ax=ax, label=f"{label} [{unit}]{ends}", extend=colour_extend(name))
    return ax, im


#: The mark a slice file carries in its metadata (PNG text, SVG creator, PDF creator), so that a
#: rerun replaces its own file and never a file of the user's that happens to have the name.
SLICE_MARK = "deltasens slice"


def is_slice_file(path) -> bool:
    """Whether ``path`` is a map written by :func:`save_slice` (its metadata carries SLICE_MARK)."""
    return is_marked(path, SLICE_MARK)


def save_slice(sl: dict, name: str, path) -> None:
    """Draw one index on one slice into ``path`` (.png, .svg or .pdf), atomically, marked as ours."""
    plt = setup()
    ax, _ = plot_slice(sl, name)
    try:
        save_marked(ax.figure, path, SLICE_MARK)
    finally:
        plt.close(ax.figure)


#: The maps that gain a second colour bar in the tool's own units: (unit, factor from mm or rad).
ERROR_AXES = {"sigma_p_inf_2": ("µm", 1e3), "sigma_r_inf_inf": ("arcmin", 180 * 60 / np.pi)}


def _ticks(coords) -> list:
    """Three to five round ticks within the coordinates' range (the panels are small)."""
    from matplotlib.ticker import MaxNLocator

    lo, hi = float(coords[0]), float(coords[-1])
    # none at the panel's very edge, where its label would run into the next panel's first one ("800-800")
    edge = TICK_EDGE * (hi - lo)
    return [t for t in MaxNLocator(4).tick_values(lo, hi) if lo + edge <= t <= hi - edge]


#: The share of a panel's width at either end that has no tick.
TICK_EDGE = 0.08

#: The fixed layout of the map grids, in inches: one panel, the gaps, the margins.
PANEL_IN = 2.35
GAP_IN = 0.12
MARGIN_IN = {"left": 0.75, "right": 1.9, "bottom": 0.55, "top": 0.6, "title": 0.28}
#: The figure title's characters per inch of width, and the height of each further line of it [in].
TITLE_CHARS_PER_IN = 11.0
TITLE_LINE_IN = 0.25


def plot_index_maps(slices: list[dict], name: str, zs, alphas, actuator_error=None, actuator_words=""):
    """All slices of one index on one colour scale: rows z, columns alpha.

    The panels sit at fixed positions (no layout engine: laying out 14 panels
    again for every format was most of a report's time), with ticks and labels
    on the outer panels only.  With ``actuator_error`` (one bound for every joint
    [rad]) the maps of ERROR_AXES get a second scale on their colour bar: the
    tool error itself (sigma times the bound) in µm or arc-minutes.  Returns
    the figure.
    """
    plt = setup()
    from matplotlib.colors import LogNorm, Normalize

    values = np.concatenate([np.where(s["theoretical"], s[name], np.nan).ravel() for s in slices])
    vmin, vmax, log = colour_range(values, name)
    nr, nc = len(zs), len(alphas)
    m = MARGIN_IN
    row_in = PANEL_IN + m["title"]
    width = m["left"] + nc * PANEL_IN + (nc - 1) * GAP_IN + m["right"]
    label, unit = INDEX_INFO[name]
    ends = f" ({ENDS[name]})" if name in ENDS else ""
    title = (
        f"{label}{ends}: black line = boundary of the collision-free workspace, dimmed outside it; blank = unreachable"
    )
    # a figure of one or two columns (a platform that does not turn) is narrower than the title's one line
    lines = textwrap.wrap(title, max(40, int(width * TITLE_CHARS_PER_IN)))
    height = m["bottom"] + nr * row_in + (nr - 1) * GAP_IN + m["top"] + (len(lines) - 1) * TITLE_LINE_IN
    fig = plt.figure(figsize=(width, height))
    by_key = {(s["z"], s["alpha"]): s for s in slices}
    ticks = [_ticks(slices[0][c]) for c in ("x", "y")]
    for i, z in enumerate(zs):
        for j, a in enumerate(alphas):
            left = m["left"] + j * (PANEL_IN + GAP_IN)
            bottom = m["bottom"] + (nr - 1 - i) * (row_in + GAP_IN)
            ax = fig.add_axes((left / width, bottom / height, PANEL_IN / width, PANEL_IN / height))
            _, im = plot_slice(by_key[(float(z), float(a))], name, ax=ax, vmin=vmin, vmax=vmax, log=log, colorbar=False)
            ax.set_xticks(ticks[0])  # fixed ticks: no locator runs, and the same on every panel
            ax.set_yticks(ticks[1])
            ax.title.set_fontsize(9)
            ax.tick_params(labelsize=8, labelbottom=i == nr - 1, labelleft=j == 0)
            ax.set_xlabel("x [mm]" if i == nr - 1 else "", fontsize=9)
            ax.set_ylabel("y [mm]" if j == 0 else "", fontsize=9)
    norm = LogNorm(vmin, vmax) if log else Normalize(vmin, vmax)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=CMAP)
    top = m["bottom"] + nr * row_in + (nr - 1) * GAP_IN - m["title"]
    bar_left = m["left"] + nc * PANEL_IN + (nc - 1) * GAP_IN + 0.75
    cax = fig.add_axes((bar_left / width, 0.9 * m["bottom"] / height, 0.16 / width, (top - 0.9 * m["bottom"]) / height))
    bar = fig.colorbar(sm, cax=cax, label=f"{label} [{unit}]", extend=colour_extend(name))
    if actuator_error is not None and name in ERROR_AXES:
        words, factor = ERROR_AXES[name]
        k = actuator_error * factor
        second = bar.ax.secondary_yaxis("left", functions=(lambda v: v * k, lambda u: u / k))
        second.set_ylabel(f"tool error [{words}] at {actuator_words}")
    fig.suptitle("\n".join(lines), y=1 - 0.25 / height, va="top" if len(lines) > 1 else "center")
    return fig
