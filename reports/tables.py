"""The numbers of the report: global figures, SVD shortcuts against exact values, certificates.

Each function returns plain rows (dicts of numbers) that the report prints,
plots and writes to summary.json.
"""

from __future__ import annotations

import numpy as np

from sensitivity import APPROXIMATES, SIGMA_KEYS, kinematic_sensitivity, svd_approximations
from sensitivity.approximations import UPPER
from workspace.filters.classify import classify
from workspace.filters.evaluate import own_names
from workspace.robots.indices import columns
from workspace.units import from_degrees, to_degrees


def free_poses(ds, ia=None, limit=None):
    """Collision-free poses of the dataset (N, 4) [mm, rad], optionally one alpha, evenly thinned."""
    rows = []
    alphas = from_degrees(ds["alpha"].values)
    for k in range(len(alphas)) if ia is None else [ia]:
        free = ds["collision_free"].isel(alpha=k).values.astype(bool)
        iz, iy, ix = np.nonzero(free)
        P = np.column_stack([ds["x"].values[ix], ds["y"].values[iy], ds["z"].values[iz], np.full(len(iz), alphas[k])])
        rows.append(P)
    P = np.concatenate(rows) if rows else np.zeros((0, 4))
    if limit is not None and len(P) > limit:
        P = P[np.linspace(0, len(P) - 1, limit).astype(int)]  # deterministic, spread over the set
    return P


def global_rows(ds) -> list[dict]:
    """Per alpha: global conditioning index and the mean / worst of every sensitivity (collision-free; those
    the dataset has: a delta3's has no rotation ones)."""
    rows = []
    for ia, alpha in enumerate(ds["alpha"].values):
        sub = ds.isel(alpha=ia)
        free = sub["collision_free"].values.astype(bool)
        row = {"alpha_deg": float(alpha), "poses": int(free.sum())}
        dex = sub["dexterity"].values[free].astype(float)
        row["gci"] = float(dex.mean()) if free.any() else float("nan")
        row["dexterity_min"] = float(dex.min()) if free.any() else float("nan")
        man = sub["manipulability"].values[free].astype(float)
        row["manipulability_mean"] = float(man.mean()) if free.any() else float("nan")
        for key in (k for k in SIGMA_KEYS if k in ds):
            v = sub[key].values[free].astype(float)
            stats = (v.mean(), np.median(v), np.percentile(v, 95), v.max()) if free.any() else [np.nan] * 4
            for label, value in zip(("mean", "median", "p95", "max"), stats):
                row[f"{key}_{label}"] = float(value)
        rows.append(row)
    return rows


def approximation_rows(robot, P) -> tuple[list[dict], dict]:
    """approx / exact over the poses P (N, 4): median, 95th percentile, max, min, where worst.

    Returns the rows (one per approximation and exact index it stands in for)
    and the arrays {name: ratio (N,)} of each row for the maps.
    """
    K = robot.inverse_jacobian(P)
    rotation, translation = columns(robot)
    exact = kinematic_sensitivity(K, rotation, translation, on_singular="inf")
    approx = svd_approximations(K, rotation, translation)
    ok = exact.ok
    rows, ratios = [], {}
    for name, kinds in APPROXIMATES.items():
        for target, kind in ((t, k) for t, k in kinds.items() if t in own_names(robot, SIGMA_KEYS)):
            r = approx[name][ok] / exact[target][ok]
            if r.size == 0:  # no collision-free pose: nothing to compare
                rows.append(_empty_approximation_row(name, target, kind))
                ratios[(name, target)] = r
                continue
            worst = int(np.argmax(np.abs(np.log(r))))
            Pw = P[ok][worst]
            rows.append(
                {
                    "approximation": name,
                    "exact": target,
                    "kind": kind,
                    "guaranteed_bound": kind == UPPER,
                    "median": float(np.median(r)),
                    "p95": float(np.percentile(r, 95)),
                    "max": float(r.max()),
                    "min": float(r.min()),
                    # below 1 by more than rounding (the bounds are tight at some poses)
                    "under_estimates": float(np.mean(r < 1 - 1e-9)),
                    "worst_pose": [float(Pw[0]), float(Pw[1]), float(Pw[2])]
                    + ([float(to_degrees(Pw[3]))] if robot.turns else []),
                    "worst_ratio": float(r[worst]),
                }
            )
            ratios[(name, target)] = r
    return rows, ratios


def _empty_approximation_row(name, target, kind) -> dict:
    nan = float("nan")
    return {
        "approximation": name,
        "exact": target,
        "kind": kind,
        "guaranteed_bound": kind == UPPER,
        **dict.fromkeys(("median", "p95", "max", "min", "under_estimates"), nan),
        "worst_pose": None,
        "worst_ratio": nan,
    }


def certificate(robot, P) -> dict:
    """Closed forms against the convex programs on the poses P: disagreement and solver statuses."""
    K = robot.inverse_jacobian(P)
    rotation, translation = columns(robot)
    closed = kinematic_sensitivity(K, rotation, translation, method="closed", on_singular="inf")
    convex = kinematic_sensitivity(K, rotation, translation, method="convex", on_singular="inf")
    both = closed.ok & convex.ok
    worst = {
        key: float(np.max(np.abs(convex[key][both] - closed[key][both]) / closed[key][both])) if both.any() else None
        for key in own_names(robot, SIGMA_KEYS)
    }
    statuses = {str(s): int(n) for s, n in zip(*np.unique(convex.status.astype(str), return_counts=True))}
    return {
        "poses": int(len(P)),
        "certified": int(both.sum()),
        "max_relative_difference": worst,
        "overall_max_relative_difference": max(v for v in worst.values() if v is not None) if both.any() else None,
        "convex_statuses": statuses,
    }


def paper_test_rows(robot, ds, grid) -> list[dict]:
    """Per alpha: self-collisions in the joint-limited workspace, the exact test against the paper's two readings.

    ``ds`` is the exact sweep of ``grid``; the paper's test is run on the same grid.
    """
    rows = []
    for ia in range(len(grid.alpha)):
        lim = ds["within_limits"].isel(alpha=ia).values.astype(bool)
        exact = ds["link_collision"].isel(alpha=ia).values.astype(bool) & lim
        paper, ends = np.zeros_like(exact), np.zeros_like(exact)
        for chunk in [c for c in grid.chunks() if c[0] == ia]:
            _, z0, z1 = chunk
            inside = lim[z0:z1]  # the joint-limited poses only: the others are not counted
            poses = grid.poses(chunk)[inside]
            for out, method in ((paper, "paper"), (ends, "paper-ends")):
                out[z0:z1][inside] = classify(robot, poses, collision_method=method)["link_collision"]
        rows.append(
            {
                "alpha_deg": float(ds["alpha"].values[ia]),
                "exact_link_collisions": int(exact.sum()),
                "paper_link_collisions": int(paper.sum()),
                "missed_by_paper": int((exact & ~paper).sum()),
                "false_by_paper": int((paper & ~exact).sum()),
                "missed_by_paper_ends": int((exact & ~ends).sum()),
                "false_by_paper_ends": int((ends & ~exact).sum()),
            }
        )
    return rows
