"""``deltasens pose``: everything about one pose, as text or JSON."""

from __future__ import annotations

import json
import math

import numpy as np

from sensitivity import SIGMA_KEYS
from workspace.units import from_degrees, to_degrees

#: Units and the plain-words meaning of each sensitivity, for the text output.
SIGMA_UNITS = {"p": "mm/rad", "r": "rad/rad"}
NORM_WORDS = {"2": "2-norm", "inf": "inf-norm"}


def pose_report(robot, x: float, y: float, z: float, alpha_deg: float, method: str) -> dict:
    """All figures of one pose as a JSON-ready dict (non-finite numbers as None).

    Parameters
    ----------
    robot : workspace.Robot
    x, y, z : float [mm] (z down)
    alpha_deg : float [deg]
    method : {"closed", "convex"}
    """
    pose = np.array([x, y, z, float(from_degrees(alpha_deg))])
    out = robot.indices(pose, method=method)
    ok = out["status"] == "ok"
    K = out["K"]
    J = None
    if ok:
        J = np.linalg.inv(K) if K.shape[0] == K.shape[1] else np.linalg.pinv(K)
    res = {
        "robot": robot.name,
        "pose": {"x_mm": x, "y_mm": y, "z_mm": z, "alpha_deg": alpha_deg},
        "method": method,
        "theta_deg": _clean(to_degrees(out["theta"])) if out["reachable"] else None,
        "K": _clean(K) if ok else None,
        "J": _clean(J) if ok else None,
    }
    for key in SIGMA_KEYS:
        res[key] = _clean(out[key]) if ok else None
    res["manipulability"] = _clean(out["manipulability"]) if ok else None
    res["kappa"] = _clean(out["kappa"]) if ok else None
    res["kappa_unscaled"] = _clean(out["kappa_unscaled"]) if ok else None
    res["dexterity"] = _clean(out["dexterity"]) if ok else None
    res["characteristic_length_mm"] = robot.characteristic_length
    res["reachable"] = bool(out["reachable"])
    res["singular"] = bool(out["singular"])
    res["serial_singular"] = bool(out["serial_singular"])
    res["parallel_singular"] = bool(out["parallel_singular"])
    res["status"] = str(out["status"])
    return res


def _clean(value):
    """ndarray / float -> nested lists of float, with NaN and inf as None (JSON has neither)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        v = float(arr)
        return v if math.isfinite(v) else None
    return [_clean(v) for v in arr]


def format_json(res: dict) -> str:
    return json.dumps(res, indent=2)


def _matrix(rows, fmt="{:>12.6g}") -> list[str]:
    return ["  " + " ".join(fmt.format(v) for v in row) for row in rows]


def format_text(res: dict) -> str:
    p = res["pose"]
    lines = [
        f"robot {res['robot']!r}: pose x = {p['x_mm']:g} mm, y = {p['y_mm']:g} mm, "
        f"z = {p['z_mm']:g} mm (z down), alpha = {p['alpha_deg']:g} deg",
        f"reachable: {'yes' if res['reachable'] else 'no'}    "
        f"singular: {_singular_words(res)}    status: {res['status']}",
    ]
    if res["theta_deg"] is not None:
        lines.append("theta [deg]: " + "  ".join(f"{t:.6f}" for t in res["theta_deg"]))
    if res["K"] is None:
        lines.append("no Jacobian or indices at this pose (" + res["status"].replace("_", " ") + ")")
        return "\n".join(lines)
    m = len(res["K"])
    lines.append("K = J_theta^-1 J_x  (thetadot = K xdot; columns x, y, z [rad/mm], alpha [rad/rad]):")
    lines += _matrix(res["K"])
    jname = "J = K^-1" if m == 4 else "J = K^+ (least squares)"
    lines.append(f"{jname}  (rows x, y, z [mm/rad], alpha [rad/rad]):")
    lines += _matrix(res["J"])
    lines.append(f"kinematic sensitivities ({res['method']}; worst platform error per unit actuator error):")
    for key in SIGMA_KEYS:
        _, kind, c, f = key.split("_")
        what = "translation" if kind == "p" else "rotation"
        value = res[key]
        shown = "inf" if value is None else f"{value:.9g}"
        lines.append(
            f"  {key:<16} {shown:>16} {SIGMA_UNITS[kind]:<8} "
            f"({what}, actuators bounded in {NORM_WORDS[c]}, error in {NORM_WORDS[f]})"
        )
    lines.append(f"manipulability   {res['manipulability']:.9g} mm^3/rad^3  (sqrt det(J^T J))")
    lines.append(
        f"kappa            {res['kappa']:.9g}  (homogenised, L = {res['characteristic_length_mm']:g} mm)"
        f"    1/kappa = {res['dexterity']:.9g}"
    )
    lines.append(f"kappa unscaled   {res['kappa_unscaled']:.9g}  (units mixed: a side figure)")
    return "\n".join(lines)


def _singular_words(res: dict) -> str:
    if res["serial_singular"]:
        return "yes (serial: an arm and its forearm in line)"
    if res["parallel_singular"]:
        return "yes (parallel: K loses rank)"
    return "no"
