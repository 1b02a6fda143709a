"""The labelled dataset of a grid run, its CFW table, and atomic file output."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..csv_text import dict_rows_text, number, shown
from ..filters.evaluate import (
    CODE_NAMES,
    INDEX_NAMES,
    LINEAR_CODES,
    LINEAR_MODEL,
    MASK_NAMES,
    SOLVER_CODES,
    SOLVER_STATUS,
    variables,
)
from ..robots.architecture import DEFAULT
from ..units import display_degrees
from .folder import write_file

UNITS = {
    **{k: "mm/rad" for k in INDEX_NAMES if k.startswith("sigma_p")},
    **{k: "rad/rad" for k in INDEX_NAMES if k.startswith("sigma_r")},
    "manipulability": "mm^3/rad^3",
    "dexterity": "1",
    "kappa": "1",
    "kappa_unscaled": "1 (units mixed)",
    "position_error_mm": "mm",
    "orientation_error_deg": "deg",
    "nonlinear_position_error_mm": "mm",
    "nonlinear_orientation_error_deg": "deg",
    "tool_speed_m_s": "m/s",
    "tool_force_N": "N",
    "tool_rotation_speed_deg_s": "deg/s",
    "tool_torque_Nm": "N m",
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


def _coords(grid):
    """The coordinate variables: name -> (values, attributes); alpha in degrees."""
    return {
        "alpha": (display_degrees(grid.alpha), {"units": "deg", "long_name": "platform rotation about z"}),
        "z": (grid.z, {"units": "mm", "long_name": "z (down, towards the conveyor)"}),
        "y": (grid.y, {"units": "mm"}),
        "x": (grid.x, {"units": "mm"}),
    }


def _var_attrs(name):
    if name in MASK_NAMES:
        return {"description": f"mask: {name.replace('_', ' ')}"}
    if name in CODE_NAMES:
        what, codes = {
            SOLVER_STATUS: ("outcome of the sensitivities' computation at each pose", SOLVER_CODES),
            LINEAR_MODEL: (
                "whether the first-order tool errors hold (forward kinematics at the corners)",
                LINEAR_CODES,
            ),
        }[name]
        return {
            "description": what,
            "flag_values": np.array(list(codes.values()), dtype=np.int8),
            "flag_meanings": " ".join(k.replace(" ", "_").replace("%", "_percent") for k in codes),
        }
    return {"units": UNITS[name]}


def _global_attrs(robot, grid, collision_method, method="closed"):
    return {
        "title": "deltasens workspace",
        "robot_name": robot.name,
        "robot_toml": json.dumps(robot.to_dict(), sort_keys=True),
        "step_mm": grid.step,
        "collision_method": collision_method,
        "sensitivity_method": method,
        "frame": "origin at the base centre, z down; lengths mm, alpha deg",
    } | ({} if robot.architecture == DEFAULT else {"architecture": robot.architecture})


def to_dataset(robot, grid, arrays: dict, collision_method: str, method: str = "closed"):
    """An xarray Dataset with dims (alpha, z, y, x); alpha in degrees, lengths in mm."""
    import xarray as xr

    dims = ("alpha", "z", "y", "x")
    data = {name: (dims, arrays[name], _var_attrs(name)) for name in variables(robot)}
    coords = {name: (name, values, attrs) for name, (values, attrs) in _coords(grid).items()}
    return xr.Dataset(data, coords=coords, attrs=_global_attrs(robot, grid, collision_method, method))


def _cfw_row(alpha_deg, theo, lim, link_free, free, dex_sum, step):
    cell_l = step**3 / 1e6  # mm^3 -> litres
    return {
        "alpha_deg": float(alpha_deg),
        "theoretical": int(theo),
        "joint_limited": int(lim),
        "link_free": int(link_free),
        "collision_free": int(free),
        "theoretical_l": theo * cell_l,
        "joint_limited_l": lim * cell_l,
        "link_free_l": link_free * cell_l,
        "collision_free_l": free * cell_l,
        "eta_links": link_free / lim if lim else float("nan"),
        "eta_links_conveyor": free / lim if lim else float("nan"),
        "gci": float(dex_sum / free) if free else float("nan"),
    }


def _counts(get):
    """The CFW counts, the sum of 1/kappa [float64] and the uncertified poses of arrays given by ``get(name)``."""
    lim = get("within_limits")
    free = get("collision_free")
    return (
        int(get("theoretical").sum()),
        int(lim.sum()),
        int((lim & ~get("link_collision")).sum()),
        int(free.sum()),
        float(np.nansum(get("dexterity")[free].astype(np.float64))),
        int((free & (get(SOLVER_STATUS) > 0)).sum()),
    )


def cfw_table_from_store(grid, store, method: str = "closed") -> list[dict]:
    """The CFW table (paper's Table 1): counts, volumes [L] and eta per alpha, chunk by chunk from a ChunkStore.

    With ``method`` "convex" each row also counts the collision-free poses whose
    programs were not certified (``not_certified``: their sensitivities and tool
    errors are NaN; the masks, counts and GCI are closed forms, unaffected).
    """
    totals = [np.zeros(6) for _ in grid.alpha]
    for i, (ia, _, _) in enumerate(grid.chunks()):
        res = store.load(i)
        totals[ia] += np.array(_counts(res.__getitem__), dtype=float)
    alpha_deg = _coords(grid)["alpha"][0]
    rows = []
    for a, t in zip(alpha_deg, totals):
        rows.append(_cfw_row(a, int(t[0]), int(t[1]), int(t[2]), int(t[3]), t[4], grid.step))
        if method == "convex":
            rows[-1]["not_certified"] = int(t[5])
    return rows


def _litres(v) -> str:
    """A volume for the text table: one decimal, or three significant digits below 1 L (a small robot's)."""
    return f"{v:.1f}" if v >= 1 or v == 0 else f"{v:.3g}"


def format_cfw(rows) -> str:
    head = (
        f"{'alpha':>7} {'theoretical':>12} {'joint-lim.':>11} {'link-free':>10} {'coll.-free':>10}"
        f" {'V_lim [L]':>10} {'V_free [L]':>10} {'eta_links':>9} {'eta_all':>8} {'GCI':>6}"
    )
    convex = any("not_certified" in r for r in rows)
    lines = [head + (f" {'uncertified':>11}" if convex else "")]
    for r in rows:
        lines.append(
            f"{r['alpha_deg']:>7g} {r['theoretical']:>12,d} {r['joint_limited']:>11,d} {r['link_free']:>10,d}"
            f" {r['collision_free']:>10,d} {_litres(r['joint_limited_l']):>10} {_litres(r['collision_free_l']):>10}"
            f" {shown(r['eta_links'], '.4f'):>9} {shown(r['eta_links_conveyor'], '.4f'):>8} {shown(r['gci'], '.3f'):>6}"
            + (f" {r['not_certified']:>11,d}" if convex else "")
        )
    if any(r["joint_limited"] == 0 for r in rows):
        lines.append("-: undefined (eta needs a pose within the joint limits, the GCI a collision-free one)")
    elif any(r["collision_free"] == 0 for r in rows):
        lines.append("-: undefined (the GCI needs a collision-free pose)")
    return "\n".join(lines)


class HDF5WriteError(OSError):
    """HDF5 failed to write a file (a full disk, a vanished folder).

    After such a failure HDF5's library state is broken and the interpreter can
    crash as it exits; :attr:`library_state_lost` tells a front end to leave at
    once (``os._exit``) after saying so.
    """

    library_state_lost = True

    def __init__(self, path, exc):
        text = str(exc)
        code = getattr(exc, "errno", None) or (28 if "No space left" in text or "errno = 28" in text else None)
        reason = os.strerror(code) if code else text.splitlines()[0]
        super().__init__(code, f"cannot write {str(path)!r}: {reason}")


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


#: every variable is compressed (the NaN-filled indices shrink by an order of magnitude)
COMPRESSION = {"compression": "gzip", "compression_opts": 1}


def write_netcdf_from_store(robot, grid, store, collision_method, path, method="closed"):
    """The dataset of a sweep as NetCDF 4 (HDF5), compressed, written chunk by chunk from a ChunkStore.

    Memory stays bounded by a chunk; the file appears atomically (written under
    a temporary name, then renamed).

    Written with h5netcdf directly, in chunk order, so the file is byte-identical
    run after run; xarray reads it back (masks as int8 with ``dtype = "bool"``,
    xarray's own encoding of booleans).
    """
    import h5netcdf

    dims = ("alpha", "z", "y", "x")
    nz = max(c[2] - c[1] for c in grid.chunks())
    hchunks = (1, min(nz, len(grid.z)), len(grid.y), len(grid.x))

    def write(p):
        with h5netcdf.File(p, "w") as f:
            f.dimensions = dict(zip(dims, grid.shape))
            for name, (values, attrs) in _coords(grid).items():
                v = f.create_variable(name, (name,), data=np.asarray(values, dtype=np.float64))
                v.attrs.update(attrs)
            names = variables(robot)  # a delta3's results hold no rotation variables
            for name in names:
                if name in MASK_NAMES:
                    v = f.create_variable(name, dims, dtype="i1", chunks=hchunks, **COMPRESSION)
                    v.attrs["dtype"] = "bool"
                elif name in CODE_NAMES:
                    # no fill value: -1 is a code ("no indices kept"), not a gap
                    v = f.create_variable(name, dims, dtype="i1", chunks=hchunks, **COMPRESSION)
                else:
                    v = f.create_variable(
                        name, dims, dtype="f4", chunks=hchunks, fillvalue=np.float32(np.nan), **COMPRESSION
                    )
                    v.attrs["_FillValue"] = np.float32(np.nan)
                v.attrs.update(_var_attrs(name))
            for i, (ia, z0, z1) in enumerate(grid.chunks()):
                res = store.load(i)
                for name in names:
                    kind = "i1" if name in MASK_NAMES or name in CODE_NAMES else "f4"
                    f.variables[name][ia, z0:z1] = res[name].astype(kind)
            f.attrs.update(_global_attrs(robot, grid, collision_method, method))

    try:
        _atomic(path, write)
    except (OSError, RuntimeError) as exc:  # HDF5 reports a full disk as either
        raise HDF5WriteError(path, exc) from None


def write_csv(rows, path):
    def write(p):
        columns = CFW_COLUMNS + (("not_certified",) if any("not_certified" in r for r in rows) else ())
        write_file(p, dict_rows_text(rows, columns, lambda v: number(v, ".10g") if isinstance(v, float) else v))

    _atomic(path, write)
