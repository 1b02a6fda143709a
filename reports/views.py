"""Drawings: the robot in one pose, 3-D views of the workspaces, and sections of what each filter removes."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from workspace.robots.architecture import full_poses
from workspace.robots.geometry import chain_axes
from workspace.robots.kinematics import jacobians
from workspace.units import to_degrees

from .style import setup

#: categories of the section maps, in order, with their colours
CATEGORIES = (
    ("collision-free", "#4c72b0"),
    ("joint limits", "#dddddd"),
    ("link collision", "#c44e52"),
    ("conveyor", "#dd8452"),
)


def draw_robot(robot, pose, ax=None):
    """The chains, platform, tool and conveyor at ``pose`` (x, y, z [mm], alpha [rad]), 3-D; z drawn down."""
    plt = setup()
    if ax is None:
        fig = plt.figure(figsize=(6.4, 5.6))
        ax = fig.add_subplot(projection="3d")
    jac = jacobians(robot, full_poses(robot, np.asarray(pose, dtype=float)))
    _, w, A = chain_axes(robot)
    B, C = jac["B"], jac["C"]
    P = np.asarray(pose[:3], dtype=float)
    t = np.linspace(0, 2 * np.pi, 80)
    base = robot.R * np.stack([np.cos(t), np.sin(t), 0 * t], -1)
    ax.plot(*base.T, color="k", lw=1.5, label="base")
    for i in range(robot.m):
        ax.plot(*np.stack([A[i], B[i]]).T, color="#c44e52", lw=4, label="upper arms" if i == 0 else None)
        # a parallelogram's two rods lie half its width either side of its centre line, along w_i
        h = 0.5 * robot.forearm_width
        for k, d in enumerate((h, -h) if h else (0.0,)):
            rod = np.stack([B[i], C[i]]) + d * w[i]
            ax.plot(*rod.T, color="#4c72b0", lw=2, label="forearms" if i == k == 0 else None)
        ax.scatter(*A[i], color="k", s=12)
    disc = P + robot.bodies.platform_disc_radius * np.stack([np.cos(t), np.sin(t), 0 * t], -1)
    ax.plot(*disc.T, color="#55a868", lw=2, label="platform")
    ax.plot(*np.stack([P, P + [0, 0, robot.bodies.tool_length]]).T, color="#8172b2", lw=3, label="tool")
    con = robot.conveyor
    if con.enabled:
        xs = np.array([-700, 700, 700, -700, -700])
        ys = con.y_center + con.half_width * np.array([-1, -1, 1, 1, -1])
        ax.plot(xs, ys, np.full(5, con.top_z), color="#dd8452", lw=2, label="conveyor top")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm] (down)")
    # z points down: draw it downwards, from above the highest elbow (an arm may rise above the base)
    ax.set_zlim(max(1200, con.top_z + 50), min(-100.0, float(np.min(B[:, 2])) - 50.0))
    ax.set_box_aspect((1, 1, 0.8))
    ax.legend(loc="upper left", fontsize=8)
    rotation = r", $\alpha$" + f"={to_degrees(pose[3]):g}°" if robot.turns else ""
    ax.set_title(f"{robot.name}: pose x={pose[0]:g}, y={pose[1]:g}, z={pose[2]:g} mm" + rotation)
    return ax


def surface_points(mask: np.ndarray) -> np.ndarray:
    """Boolean (z, y, x): points of ``mask`` with at least one 6-neighbour outside it."""
    pad = np.pad(mask, 1, constant_values=False)
    inner = pad[1:-1, 1:-1, 1:-1]
    full = inner.copy()
    for axis in range(3):
        for shift in (1, -1):
            full &= np.roll(pad, shift, axis=axis)[1:-1, 1:-1, 1:-1]
    return inner & ~full


class Cloud(NamedTuple):
    """The points of a workspace's surface to draw in 3-D [mm], and how many poses the workspace holds."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    count: int


def surface_cloud(coords, mask: np.ndarray, max_points: int = 25000) -> Cloud:
    """The surface points of ``mask`` (bool (z, y, x) on the grid ``coords`` = (x, y, z)), at most ``max_points``."""
    x, y, z = coords
    iz, iy, ix = np.nonzero(surface_points(mask))  # the surfaces say it all, and draw fast
    if len(iz) > max_points:
        keep = np.random.default_rng(0).choice(len(iz), max_points, replace=False)  # the same every run
        iz, iy, ix = iz[keep], iy[keep], ix[keep]
    return Cloud(x[ix], y[iy], z[iz], int(mask.sum()))


def plot_workspace_3d(kept: Cloud, removed: Cloud, zlim, title: str, ax=None, xlim=None, ylim=None):
    """The surface of a workspace (light) and the points a filter removed from it (red), 3-D.

    ``kept`` and ``removed`` come from :func:`surface_cloud`; ``zlim`` is (top, bottom) [mm] (z drawn down);
    ``xlim``, ``ylim`` [mm] fix the other axes (the panels of one figure share them, so that a workspace
    that shrinks as the platform turns is seen to shrink; default: from the points).
    """
    plt = setup()
    if ax is None:
        fig = plt.figure(figsize=(5.4, 4.8))
        ax = fig.add_subplot(projection="3d")
    for cloud, colour, label, size in ((kept, "#4c72b0", "kept", 1.0), (removed, "#c44e52", "removed", 1.5)):
        ax.scatter(
            cloud.x,
            cloud.y,
            cloud.z,
            s=size,
            c=colour,
            alpha=0.3 if colour == "#4c72b0" else 0.5,
            label=f"{label}: {cloud.count:,d} poses",
            depthshade=False,
            linewidths=0,
            rasterized=True,
        )
    ax.set_zlim(*zlim)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_box_aspect((1, 1, 0.8))
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8, markerscale=6)
    return ax


def section_categories(sub) -> np.ndarray:
    """Per point of a dataset selection: -1 outside the theoretical workspace, else the CATEGORIES index."""
    theo = sub["theoretical"].values.astype(bool)
    lim = sub["within_limits"].values.astype(bool)
    link = sub["link_collision"].values.astype(bool)
    conv = sub["conveyor_collision"].values.astype(bool)
    cat = np.full(theo.shape, -1)
    cat[theo & ~lim] = 1
    cat[lim & conv] = 3
    cat[lim & link] = 2  # a pose hit by both is shown as a link collision
    cat[lim & ~link & ~conv] = 0
    return cat


def plot_section(ds, ia: int, y0: float = 0.0, ax=None, turns=True):
    """The x-z section at y = y0 (nearest grid plane): what each filter removes (``turns``: title its alpha)."""
    plt = setup()
    from matplotlib.colors import ListedColormap

    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.2))
    iy = int(np.argmin(np.abs(ds["y"].values - y0)))
    sub = ds.isel(alpha=ia, y=iy)
    cat = section_categories(sub).astype(float)
    cat[cat < 0] = np.nan
    x, z = ds["x"].values, ds["z"].values
    step = float(ds.attrs["step_mm"])
    cmap = ListedColormap([c for _, c in CATEGORIES]).with_extremes(bad="white")
    ax.imshow(
        np.ma.masked_invalid(cat),
        origin="upper",
        cmap=cmap,
        vmin=-0.5,
        vmax=len(CATEGORIES) - 0.5,
        extent=(x[0] - step / 2, x[-1] + step / 2, z[-1] + step / 2, z[0] - step / 2),
        interpolation="nearest",
    )
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm] (down)")
    rotation = ", " + r"$\alpha$" + f" = {float(ds['alpha'][ia]):g}°" if turns else ""
    ax.set_title(f"section y = {ds['y'].values[iy]:g} mm" + rotation)
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(color=c, label=n) for n, c in CATEGORIES], loc="lower left", fontsize=7, framealpha=0.9)
    return ax
