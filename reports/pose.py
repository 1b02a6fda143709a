"""``deltasens pose``: everything about one pose, as text or JSON."""

from __future__ import annotations

import json
import math

import numpy as np

from sensitivity import SIGMA_KEYS, worst_case
from workspace.design.belt import pick_height
from workspace.robots.architecture import architecture
from workspace.robots.capability import robot_capability
from workspace.robots.forward import nonlinear_errors
from workspace.units import (
    angle_from_degrees,
    arcsec_words,
    from_arcsec,
    reduced_degrees,
    to_arcsec,
    to_degrees,
)

#: Units and the plain-words meaning of each sensitivity, for the text output.
SIGMA_UNITS = {"p": "mm/rad", "r": "rad/rad"}
NORM_WORDS = {"2": "2-norm", "inf": "inf-norm"}


def pose_report(robot, x: float, y: float, z: float, alpha_deg: float, method: str, worst: bool = False) -> dict:
    """All figures of one pose as a JSON-ready dict (non-finite numbers as None).

    Parameters
    ----------
    robot : workspace.Robot
    x, y, z : float [mm] (z down)
    alpha_deg : float [deg], or None for a robot whose platform does not turn (a delta3: its report has no alpha)
    method : {"closed", "convex"}
    worst : also the worst case of every sensitivity (``worst_case``), at the robot's actuator errors
    """
    turns = robot.turns
    # a rotation, reduced exactly modulo 360 deg (1e300 deg is the rotation it names)
    pose = np.array([x, y, z, float(angle_from_degrees(alpha_deg))]) if turns else np.array([x, y, z])
    out = robot.indices(pose, method=method)
    ok = out["status"] == "ok"
    # K, J and the closed-form indices exist wherever the pose is reachable and not singular; only
    # the sensitivities (and the tool errors) depend on a convex solve that may not be certified
    exists = bool(out["reachable"]) and not bool(out["singular"])
    K = out["K"]
    J = None
    if exists:
        J = np.linalg.inv(K) if K.shape[0] == K.shape[1] else np.linalg.pinv(K)
    where = {"x_mm": x, "y_mm": y, "z_mm": z}
    if turns:
        where.update(alpha_deg=alpha_deg, alpha_mod_360_deg=float(reduced_degrees(alpha_deg)))
    res = {"robot": robot.name}
    if not turns:  # the paper's kind unsaid: its pose documents as they were
        res["architecture"] = robot.architecture
    res.update(
        {
            "pose": where,
            "method": method,
            "theta_deg": _clean(to_degrees(out["theta"])) if out["reachable"] else None,
            "K": _clean(K) if exists else None,
            "J": _clean(J) if exists else None,
        }
    )
    for key in (k for k in SIGMA_KEYS if k in out):  # a platform that does not turn has no sigma_r
        res[key] = _clean(out[key]) if ok else None
    for key in ("manipulability", "kappa", "kappa_unscaled", "dexterity"):
        res[key] = _clean(out[key]) if exists else None
    res["actuator_error_arcsec"] = _clean(to_arcsec(robot.actuator_error))
    res["position_error_mm"] = _clean(out["position_error_mm"]) if ok else None
    if turns:
        res["orientation_error_deg"] = _clean(out["orientation_error_deg"]) if ok else None
    res["nonlinear"] = _nonlinear(robot, pose) if exists else None
    res["capability"] = _capability(robot, pose, method) if exists else None
    if worst:
        res["worst_case"] = _worst_cases(robot, K, method) if ok else None
    if turns:  # L homogenises the rotation column; a K without one has nothing for it to do
        res["characteristic_length_mm"] = robot.characteristic_length
    res["pick_height_mm"] = pick_height(robot)  # the platform's z with the tool tip on the belt (None: no conveyor)
    res["reachable"] = bool(out["reachable"])
    res["singular"] = bool(out["singular"])
    res["serial_singular"] = bool(out["serial_singular"])
    res["parallel_singular"] = bool(out["parallel_singular"])
    res["status"] = str(out["status"])
    return res


def _nonlinear(robot, pose) -> dict:
    """The tool's worst errors over the corners of the actuator-error box by forward kinematics, and whether
    the first-order ones hold (within 10%, every corner with a pose of this assembly mode)."""
    turns = robot.turns
    if robot.m != len(robot.dofs):
        out = {"position_error_mm": None, "orientation_error_deg": None, "linear_model_valid": None}
        out.update(every_corner_solved=None, note="not checked: a redundant robot's corners are over-determined")
        return out
    nl = nonlinear_errors(robot, pose)
    out = {"position_error_mm": _clean(nl.position_error_mm)}
    if turns:
        out["orientation_error_deg"] = _clean(nl.orientation_error_deg)
    out.update(linear_model_valid=bool(nl.linear_model_valid), every_corner_solved=bool(nl.solved))
    return out


def _capability(robot, pose, method) -> dict:
    """The tool's speeds and forces the drives guarantee here (docs/model.md, section 18), with their bounds."""
    cap = robot_capability(robot, pose, method=method)
    out = {
        "max_speed_deg_s": _clean(to_degrees(robot.drives.max_speed)),
        "max_torque_Nm": _clean(robot.drives.max_torque),
    }
    out.update({k: _clean(v) for k, v in cap.to_dict().items()})
    out["certified"] = bool(cap.certified)
    return out


def _worst_cases(robot, K, method) -> dict:
    """Per sensitivity: its value with the robot's actuator errors, the joint error pattern and the platform error."""
    arch = architecture(robot.architecture)
    out = {}
    keys = [k for k in SIGMA_KEYS if arch.turns or k.startswith("sigma_p")]
    for key in keys:
        w = worst_case(K, arch.rotation, arch.translation, key, actuator_error=robot.actuator_error, method=method)
        e = np.asarray(robot.actuator_error)
        out[key] = {
            "value": _clean(w.value),
            "unit": "mm" if key.startswith("sigma_p") else "rad",
            "actuator_error_rad": _clean(w.actuator),
            "actuator_error_per_bound": _clean(w.actuator / e),
            "pattern": pattern(w.actuator / e),
            "platform_error": _clean(w.platform),
            "direction": _clean(_direction(w.platform, key, arch)),
            "status": str(w.status),
        }
    return out


def pattern(ratio) -> str:
    """The joint error pattern, e.g. ``+e1 -e2 +e3 -e4`` (a joint off by less than its bound shows its share)."""
    words = []
    for i, r in enumerate(np.asarray(ratio, dtype=float), start=1):
        if not np.isfinite(r):
            return "-"
        sign = "+" if r >= 0 else "-"
        # a share is written apart from its joint: -0.5 e1, not -0.500e1 (which reads as -5.0)
        words.append(f"{sign}e{i}" if abs(abs(r) - 1) < 1e-6 else f"{r:+.3g} e{i}")
    return " ".join(words)


def _direction(platform, key, arch) -> np.ndarray:
    """The unit direction of the platform error of the sensitivity's kind (x, y, z or alpha)."""
    idx = list(arch.translation) if key.startswith("sigma_p") else list(arch.rotation)
    v = np.asarray(platform, dtype=float)[idx]
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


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
    turns = "alpha_deg" in p
    where = f"robot {res['robot']!r}: pose x = {p['x_mm']:g} mm, y = {p['y_mm']:g} mm, z = {p['z_mm']:g} mm (z down)"
    if turns:
        where += f", alpha = {p['alpha_deg']:g} deg" + (
            f" (that is {p['alpha_mod_360_deg']:g} deg)" if p["alpha_mod_360_deg"] != p["alpha_deg"] else ""
        )
    else:
        where += f" ({res['architecture']}: the platform translates only)"
    lines = [
        where,
        f"reachable: {'yes' if res['reachable'] else 'no'}    "
        f"singular: {_singular_words(res)}    status: {res['status']}",
    ]
    if res.get("pick_height_mm") is not None:
        lines.append(_pick_words(res["pick_height_mm"], p["z_mm"]))
    if res["theta_deg"] is not None:
        lines.append("theta [deg]: " + "  ".join(f"{t:.6f}" for t in res["theta_deg"]))
    if res["K"] is None:
        lines.append("no Jacobian or indices at this pose (" + res["status"].replace("_", " ") + ")")
        return "\n".join(lines)
    m, n = len(res["K"]), len(res["K"][0])
    cols = "columns x, y, z [rad/mm], alpha [rad/rad]" if turns else "columns x, y, z [rad/mm]"
    lines.append(f"K = J_theta^-1 J_x  (thetadot = K xdot; {cols}):")
    lines += _matrix(res["K"])
    jname = "J = K^-1" if m == n else "J = K^+ (least squares)"
    rows = "rows x, y, z [mm/rad], alpha [rad/rad]" if turns else "rows x, y, z [mm/rad]"
    lines.append(f"{jname}  ({rows}):")
    lines += _matrix(res["J"])
    lines.append(f"kinematic sensitivities ({res['method']}; worst platform error per unit actuator error):")
    if res["status"] != "ok":
        lines.append(f"  (the convex programs were not certified here: {res['status']}; no sensitivity is given)")
    for key in (k for k in SIGMA_KEYS if k in res):
        _, kind, c, f = key.split("_")
        what = "translation" if kind == "p" else "rotation"
        value = res[key]
        shown = "-" if value is None else f"{value:.9g}"  # None here: the programs were not certified
        lines.append(
            f"  {key:<16} {shown:>16} {SIGMA_UNITS[kind]:<8} "
            f"({what}, actuators bounded in {NORM_WORDS[c]}, error in {NORM_WORDS[f]})"
        )
    lines.append(f"manipulability   {_big(res['manipulability'])} mm^3/rad^3  (sqrt det(J^T J))")
    if turns:
        lines.append(
            f"kappa            {_big(res['kappa'])}  (homogenised, L = {res['characteristic_length_mm']:g} mm)"
            f"    1/kappa = {_big(res['dexterity'])}"
        )
        lines.append(f"kappa unscaled   {_big(res['kappa_unscaled'])}  (units mixed: a side figure)")
    else:  # every column of K in rad/mm: nothing to homogenise
        lines.append(
            f"kappa            {_big(res['kappa'])}  (K's columns all in rad/mm)    1/kappa = {_big(res['dexterity'])}"
        )
    joints = f"with every joint off by up to {arcsec_words(from_arcsec(res['actuator_error_arcsec']))}"
    nl = res.get("nonlinear") or {}
    beyond = nl.get("linear_model_valid") is False
    if beyond:  # no number: the first-order one does not hold, and some corner may have no pose at all
        why = "some corner of the error box has no pose" if not nl["every_corner_solved"] else "it differs by over 10%"
        lines.append(f"{joints}: tool errors beyond the linear model ({why} by forward kinematics)")
    else:
        rotation = f", rotation error {_arcmin(res['orientation_error_deg'])}" if turns else ""
        lines.append(f"{joints}: tool position error {_um(res['position_error_mm'])}{rotation}")
        if nl.get("linear_model_valid"):
            exact = _um(nl["position_error_mm"]) + (f", {_arcmin(nl['orientation_error_deg'])}" if turns else "")
            lines.append(
                f"  by forward kinematics at the corners of the error box: {exact} (the first-order model holds here)"
            )
    if res.get("capability"):
        lines += _capability_lines(res["capability"], turns)
    if res.get("worst_case"):
        lines.append("worst cases (joint error pattern -> platform error direction):")
        width = max(len(w["pattern"]) for w in res["worst_case"].values())
        for key, w in res["worst_case"].items():
            v = w["value"]
            if beyond:
                shown = "beyond linear"
            else:
                shown = "inf" if v is None else (_um(v) if w["unit"] == "mm" else _arcmin(float(to_degrees(v))))
            # a component that rounds to zero is 0 (its sign, from rounding noise, says nothing)
            d = ", ".join("-" if c is None else f"{round(c, 3) + 0.0:+.3f}" for c in w["direction"])
            lines.append(f"  {key:<16} {shown:>14}  {w['pattern']:<{width}}  direction ({d})")
    return "\n".join(lines)


def _capability_lines(cap: dict, turns: bool) -> list[str]:
    """The drives' guarantees in words: every direction first, then along each axis (a redundant robot's forces
    are not computed: said so)."""

    def each(values, unit, digits):
        return ", ".join(f"{a} {v:.{digits}g}" for a, v in zip("xyz", values)) + f" {unit}"

    bounds = _joint_words(cap["max_speed_deg_s"], "deg/s") + " and " + _joint_words(cap["max_torque_Nm"], "N m")
    held = "the rotation held still" if turns else "the platform translates only"
    if not cap["certified"]:
        return [f"capability at {bounds} per joint: the convex programs were not certified here (no figure given)"]
    lines = [
        f"capability at {bounds} per joint ({held}):",
        f"  tool speed in every direction  {cap['tool_speed_m_s']:.3g} m/s"
        f"  (along {each(cap['speed_axes_m_s'], 'm/s', 3)})",
    ]
    if cap["tool_force_N"] is None:  # more drives than the platform has DOFs: no single J
        lines.append(
            "  tool force: not computed for a redundant robot (its torques share each force among more drives)"
        )
    else:
        lines.append(
            f"  tool force in every direction  {cap['tool_force_N']:.4g} N  (along {each(cap['force_axes_N'], 'N', 4)})"
        )
    if turns:
        torque = "torque not computed" if cap["tool_torque_Nm"] is None else f"{cap['tool_torque_Nm']:.4g} N m"
        lines.append(f"  about z: {cap['tool_rotation_speed_deg_s']:.4g} deg/s, {torque} (the translation held still)")
    return lines


def _joint_words(values, unit: str) -> str:
    """One bound for every joint ("360 deg/s"), or each joint's ("360, 360, 300, 300 deg/s")."""
    shown = [f"{v:g}" for v in values]
    return f"{shown[0]} {unit}" if len(set(shown)) == 1 else ", ".join(shown) + f" {unit}"


def _pick_words(pick: float, z: float) -> str:
    """The pick height, and where the pose stands against it."""
    gap = pick - z
    where = "at it" if gap == 0 else f"{gap:g} mm above it" if gap > 0 else f"{-gap:g} mm below it"
    return f"pick height (tool tip on the belt): z = {pick:g} mm; this pose is {where}"


def _big(value) -> str:
    """A closed-form index where K exists: None only when it left the range of doubles."""
    return "inf (beyond the range of doubles)" if value is None else f"{value:.9g}"


def _um(mm) -> str:
    """A tool position error: in um with one decimal from 0.1 um to 1 mm, in mm above, three digits below."""
    if mm is None:
        return "-"
    um = mm * 1000
    if um >= 1000:
        return f"{mm:.4g} mm"
    return f"{um:.1f} um" if um >= 0.1 else f"{um:.3g} um"


def _arcmin(deg) -> str:
    """A rotation error in arcmin: two decimals from 0.01 arcmin, three significant digits below."""
    if deg is None:
        return "-"
    arcmin = deg * 60
    return f"{arcmin:.2f} arcmin" if arcmin >= 0.01 else f"{arcmin:.3g} arcmin"


def _singular_words(res: dict) -> str:
    if res["serial_singular"]:
        return "yes (serial: an arm and its forearm in line)"
    if res["parallel_singular"]:
        return "yes (parallel: K loses rank)"
    return "no"
