"""Labels, units and colour choices shared by every figure."""

from __future__ import annotations

import logging
import os
import sys
import tempfile
import warnings

import numpy as np

from sensitivity import SIGMA_KEYS
from workspace.robots.capability import POSE_KEYS as CAPABILITY_KEYS

_NORM = {"2": "2", "inf": r"\infty"}


def _sigma_label(key: str) -> str:
    _, kind, c, f = key.split("_")
    return rf"$\sigma_{{{kind},{_NORM[c]},{_NORM[f]}}}$"


#: index name -> (label, unit)
INDEX_INFO = {
    **{k: (_sigma_label(k), "mm/rad" if k.split("_")[1] == "p" else "rad/rad") for k in SIGMA_KEYS},
    "dexterity": (r"dexterity $1/\kappa$", "-"),
    "manipulability": (r"manipulability $\mu$", r"mm$^3$/rad$^3$"),
    "kappa": (r"$\kappa$", "-"),
    "kappa_unscaled": (r"$\kappa$ (unscaled)", "-"),
    "position_error_mm": ("tool position error", "mm"),
    "orientation_error_deg": ("tool rotation error", "deg"),
    "nonlinear_position_error_mm": ("tool position error by forward kinematics", "mm"),
    "nonlinear_orientation_error_deg": ("tool rotation error by forward kinematics", "deg"),
    "tool_speed_m_s": ("tool speed in every direction", "m/s"),
    "tool_force_N": ("tool force in every direction", "N"),
    "tool_rotation_speed_deg_s": ("tool rotation speed", "deg/s"),
    "tool_torque_Nm": ("tool torque about z", "N m"),
}

#: indices drawn as z-slice maps (the paper's Figs. 7-9, and all eight sensitivities)
MAP_INDICES = ("dexterity", "manipulability", *SIGMA_KEYS, "tool_speed_m_s", "tool_force_N")

#: a perceptually uniform sequential map for magnitudes
CMAP = "viridis"


def _config_dir_fallback() -> None:
    """Point matplotlib at a private temporary folder when its own is not writable.

    Matplotlib would do the same, but with a warning on every run (so a quiet
    run would not be quiet) when HOME is read-only or missing.
    """
    if os.environ.get("MPLCONFIGDIR"):
        return
    xdg, home = os.environ.get("XDG_CONFIG_HOME", ""), os.path.expanduser("~")
    # an empty HOME would make ".config" a folder of the current one (or of the file system's root)
    base = xdg if os.path.isabs(xdg) else os.path.join(home, ".config") if os.path.isabs(home) and home != "/" else ""
    folder = os.path.join(base, "matplotlib")
    writable = False
    if base:
        try:
            os.makedirs(folder, exist_ok=True)
            writable = os.access(folder, os.W_OK)
        except OSError:
            pass
    if not writable:
        os.environ["MPLCONFIGDIR"] = tempfile.mkdtemp(prefix="deltasens-matplotlib-")


def setup():
    """Matplotlib on the Agg backend with readable defaults (import lazily)."""
    if "matplotlib" not in sys.modules:
        _config_dir_fallback()
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    # a robot named in a script the fonts lack (ロボット) draws boxes in the titles; that is no reason for a
    # warning per glyph and per figure on the user's terminal (the text outputs carry the name whole)
    warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from", category=UserWarning)
    logging.getLogger("matplotlib.mathtext").setLevel(logging.ERROR)  # "Font 'default' does not have a glyph"

    plt.rcParams.update(
        {
            "font.size": 10,
            "axes.titlesize": 10,
            "axes.labelsize": 10,
            "legend.fontsize": 9,
            "figure.dpi": 110,
            "savefig.dpi": 130,
            "svg.hashsalt": "deltasens",  # identical SVGs run after run
            "svg.fonttype": "none",
            # each figure chooses its layout: a user's matplotlibrc gives none of them another one
            "figure.autolayout": False,
            "figure.constrained_layout.use": False,
        }
    )
    return plt


#: Which end of each index is the good one: "high", "low", or None where both ends are singular
#: (manipulability: 0 at a serial singularity, infinite at a parallel one).
BETTER = {
    **dict.fromkeys(SIGMA_KEYS, "low"),
    "dexterity": "high",
    "manipulability": None,
    "kappa": "low",
    "kappa_unscaled": "low",
    "position_error_mm": "low",
    "orientation_error_deg": "low",
    "nonlinear_position_error_mm": "low",
    "nonlinear_orientation_error_deg": "low",
    **dict.fromkeys(CAPABILITY_KEYS, "high"),
}

#: What the ends of an index's colour bar mean where the label alone does not say it.
ENDS = {"manipulability": "low: near a serial singularity; high: near a parallel singularity"}


def colour_range(values, name):
    """(vmin, vmax, log) shared by all panels of one index.

    The good end is the data's own extreme, so the best region is never
    saturated (dexterity runs from 0, singular, to its largest value); the bad
    end, which runs off to infinity near singularities, is the 99th (or 1st)
    percentile.  A logarithmic scale where the index spans more than a decade
    and a half.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)] if name != "dexterity" else v[np.isfinite(v)]
    if v.size == 0:
        return 0.0, 1.0, False
    if name == "dexterity":
        return 0.0, max(float(v.max()), 1e-6), False
    lo, hi = np.percentile(v, [1, 99])
    better = BETTER.get(name)
    if better == "low":
        lo = v.min()
    elif better == "high":
        hi = v.max()
    log = lo > 0 and hi / lo > 30
    return float(lo), float(hi), bool(log)


def colour_extend(name) -> str:
    """The colour bar's arrows: at the end cut short by a percentile only."""
    better = BETTER.get(name)
    if name == "dexterity":
        return "neither"
    return {"low": "max", "high": "min"}.get(better, "both")
