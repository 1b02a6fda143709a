"""The labelled dataset of a grid run, its CFW table, and atomic file output."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import numpy as np

from .evaluate import INDEX_NAMES, MASK_NAMES
from .units import to_degrees

UNITS = {
    **{k: "mm/rad" for k in INDEX_NAMES if k.startswith("sigma_p")},
    **{k: "rad/rad" for k in INDEX_NAMES if k.startswith("sigma_r")},
    "manipulability": "mm^3/rad^3",
    "dexterity": "1",
    "kappa": "1",
    "kappa_unscaled": "1 (units mixed)",
}

CFW_COLUMNS = (
    "alpha_deg",
    "theoretical",
    "joint_limited",
    "link_free",
    "collision_free",
    "theoretical_l",
    "joint_limited_l",
    "link_free_l",
    "collision_free_l",
    "eta_links",
    "eta_links_conveyor",
    "gci",
)


def to_dataset(robot, grid, arrays: dict, collision_method: str):
    """An xarray Dataset with dims (alpha, z, y, x); alpha in degrees, lengths in mm."""
    import xarray as xr

    dims = ("alpha", "z", "y", "x")
    data = {}
    for name in MASK_NAMES:
        data[name] = (dims, arrays[name], {"description": f"mask: {name.replace('_', ' ')}"})
    for name in INDEX_NAMES:
        data[name] = (dims, arrays[name], {"units": UNITS[name]})
    coords = {
        "alpha": (
            "alpha",
            np.round(to_degrees(grid.alpha), 9),  # 15, not 14.999999999999998
            {"units": "deg", "long_name": "platform rotation about z"},
        ),
        "z": ("z", grid.z, {"units": "mm", "long_name": "z (down, towards the conveyor)"}),
        "y": ("y", grid.y, {"units": "mm"}),
        "x": ("x", grid.x, {"units": "mm"}),
    }
    attrs = {
        "title": "deltasens workspace",
        "robot_name": robot.name,
        "robot_toml": json.dumps(robot.to_dict(), sort_keys=True),
        "step_mm": grid.step,
        "collision_method": collision_method,
        "frame": "origin at the base centre, z down; lengths mm, alpha deg",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def cfw_table(ds) -> list[dict]:
    """The CFW table (paper's Table 1): counts, volumes [L] and eta per alpha."""
    cell_l = float(ds.attrs["step_mm"]) ** 3 / 1e6  # mm^3 -> litres
    rows = []
    for ia, alpha in enumerate(ds["alpha"].values):
        sub = ds.isel(alpha=ia)
        theo = int(sub["theoretical"].sum())
        lim = int(sub["within_limits"].sum())
        link_free = int((sub["within_limits"] & ~sub["link_collision"]).sum())
        free = int(sub["collision_free"].sum())
        dex = sub["dexterity"].values
        rows.append(
            {
                "alpha_deg": float(alpha),
                "theoretical": theo,
                "joint_limited": lim,
                "link_free": link_free,
                "collision_free": free,
                "theoretical_l": theo * cell_l,
                "joint_limited_l": lim * cell_l,
                "link_free_l": link_free * cell_l,
                "collision_free_l": free * cell_l,
                "eta_links": link_free / lim if lim else float("nan"),
                "eta_links_conveyor": free / lim if lim else float("nan"),
                "gci": float(np.nanmean(dex)) if free else float("nan"),
            }
        )
    return rows


def format_cfw(rows) -> str:
    head = (
        f"{'alpha':>7} {'theoretical':>12} {'joint-lim.':>11} {'link-free':>10} {'coll.-free':>10}"
        f" {'V_lim [L]':>10} {'V_free [L]':>10} {'eta_links':>9} {'eta_all':>8} {'GCI':>6}"
    )
    lines = [head]
    for r in rows:
        lines.append(
            f"{r['alpha_deg']:>7g} {r['theoretical']:>12,d} {r['joint_limited']:>11,d} {r['link_free']:>10,d}"
            f" {r['collision_free']:>10,d} {r['joint_limited_l']:>10.1f} {r['collision_free_l']:>10.1f}"
            f" {r['eta_links']:>9.4f} {r['eta_links_conveyor']:>8.4f} {r['gci']:>6.3f}"
        )
    return "\n".join(lines)


def _atomic(path: Path, write):
    """Write to a temporary file beside ``path``, then rename: never a half-written file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.part")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_netcdf(ds, path):
    """NetCDF 3 (scipy backend, no extra library), atomically; xarray stores the masks as int8."""
    _atomic(path, lambda p: ds.to_netcdf(p, engine="scipy"))


def write_csv(rows, path):
    def write(p):
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=CFW_COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})
        Path(p).write_text(buf.getvalue())

    _atomic(path, write)
