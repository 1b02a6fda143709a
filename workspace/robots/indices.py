"""Every kinetostatic index of the robot at given poses: kinematics, then sensitivity."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sensitivity import kinematic_sensitivity, kinetostatic_indices, surely_regular

from ..errors import ParameterError
from ..units import to_degrees
from . import _kernel_ik
from .architecture import architecture, full_poses, own_columns
from .geometry import SERIAL_TOL
from .kinematics import inverse_jacobian_numpy, inverse_kinematics

#: The 3T1R robot's platform coordinates: x, y, z translate, alpha rotates (a delta3's: x, y, z only,
#: see :mod:`workspace.robots.architecture`).
ROTATION = (3,)
TRANSLATION = (0, 1, 2)


def columns(robot) -> tuple:
    """K's (rotational, translational) column indices for the robot's architecture (a delta3: (), (0, 1, 2))."""
    arch = architecture(robot.architecture)
    return arch.rotation, arch.translation


#: A pose is a parallel (type-2) singularity when the homogenised K_L (rotation
#: column divided by L, rows normalised) has 1/kappa below this.  The robot's rotation column is
#: computed with an absolute error of about eps b r, so 1/kappa = 1e-8 still
#: leaves sensitivities with about eight correct digits; below it they would be
#: noise, and are reported as inf.  (The sensitivity engine's own unit-free rank
#: test, RCOND_MIN, also applies.)
PARALLEL_TOL = 1e-8


METHODS = ("closed", "convex")

#: The tool's worst errors from the robot's actuator errors, with their units.
ERROR_NAMES = ("position_error_mm", "orientation_error_deg")


def _errors(robot, K, out, method) -> dict:
    """position_error_mm = sigma_p_inf_2 and orientation_error_deg = sigma_r_inf_inf, each joint off by its bound.

    With one bound e for every joint they are e times the per-radian sigma;
    otherwise the sigma of diag(1/e) K are computed.
    """
    e = np.asarray(robot.actuator_error)
    rotation, translation = columns(robot)
    if np.all(e == e[0]):
        res = {k: e[0] * out[k] for k in ("sigma_p_inf_2", "sigma_r_inf_inf") if k in out}
    else:
        res = kinematic_sensitivity(K, rotation, translation, method=method, on_singular="inf", actuator_error=e)
    errors = {"position_error_mm": res["sigma_p_inf_2"]}
    if rotation:  # a platform that does not turn has no orientation error (the key is absent, not null)
        errors["orientation_error_deg"] = to_degrees(res["sigma_r_inf_inf"])
    return errors


class Accuracy(NamedTuple):
    """The worst tool errors at each pose from the robot's actuator errors (shape (...))."""

    position_error_mm: np.ndarray  # Euclidean tool position error, each joint off by up to its bound
    orientation_error_deg: np.ndarray | None  # rotation error about z (None: a platform that does not turn)


def robot_accuracy(robot, poses) -> Accuracy:
    """How far the tool can be off at each pose, with every joint off by up to its error bound.

    Parameters
    ----------
    robot : Robot (its ``actuator_error`` [rad] per joint)
    poses : array_like, shape (..., 4): x, y, z [mm] (z down), alpha [rad]

    Returns
    -------
    Accuracy
        ``position_error_mm`` (sigma_p_inf_2 with the actuator errors) and
        ``orientation_error_deg`` (sigma_r_inf_inf), NaN where unreachable or
        serially singular, inf at parallel singularities.
    """
    out = robot_indices(robot, poses, unscaled=False)
    return Accuracy(out["position_error_mm"], out.get("orientation_error_deg"))


def _parallel(robot, K, dex) -> np.ndarray:
    """Parallel singularities: 1/kappa of K homogenised by the platform radius r, with K's rows
    normalised, below PARALLEL_TOL.

    A chain near a serial singularity makes its row of K huge and 1/kappa tiny
    without any loss of rank; normalising the rows (K_i / |K_i| is J_x's row,
    up to sign) leaves J_x, whose rank is what a parallel singularity loses.
    The rotation column is measured as an arc of the platform's own radius r,
    not of the characteristic length L of the dexterity (a reporting choice: an
    L of 1e-30 mm made every pose singular).  ``dex`` is the dexterity already
    computed with L; only the poses the plain test flags are looked at again
    (there are few).
    """
    length = robot.platform_radius
    rotation, translation = columns(robot)
    if robot.characteristic_length != length and rotation:
        dex = kinetostatic_indices(K, rotation, translation, length, unscaled=False)["dexterity"]
    flagged = np.asarray(dex < PARALLEL_TOL)
    if not flagged.any():
        return flagged
    Kf = K[flagged]
    rows = np.linalg.norm(Kf, axis=-1, keepdims=True)
    out = flagged.copy()
    # the full closed-form pass (sigmas too) rather than dexterity() alone: it takes the 3T1R
    # block kernel, so the robot's path never compiles the generic scalar one
    again = kinetostatic_indices(Kf / rows, rotation, translation, length, unscaled=False)
    out[flagged] = again["dexterity"] < PARALLEL_TOL
    return out.reshape(np.shape(dex))


def parallel_singular(robot, K) -> np.ndarray:
    """Where K (..., m, n: the robot's inverse Jacobian in mm and rad, finite) is a parallel singularity by
    :func:`indices_of_K`'s own test (its ``parallel_singular``), for a caller that needs no other index (the
    dynamics, whose torques exist only where K has full rank)."""
    rotation, translation = columns(robot)
    out = kinetostatic_indices(K, rotation, translation, robot.characteristic_length, unscaled=False)
    return _singular(robot, K, out["status"], out["dexterity"])


def _singular(robot, K, status, dexterity) -> np.ndarray:
    """The indices' verdict: K has no full rank (status "singular") or is a parallel singularity by
    :func:`_parallel`; one expression for :func:`indices_of_K` and :func:`parallel_singular`."""
    return (status == "singular") | _parallel(robot, K, dexterity)


def surely_not_singular(robot, K) -> np.ndarray:
    """Where K (..., m, n) is certainly not a parallel singularity by :func:`indices_of_K`'s test, known cheaply
    (:func:`sensitivity.surely_regular` with the platform's radius, the length of :func:`_parallel`): False means
    "not known", never "singular".  For the poses whose other indices are not wanted."""
    return surely_regular(K, columns(robot)[0], robot.platform_radius)


def _check_options(method, unscaled) -> None:
    """``method`` one of METHODS and ``unscaled`` a bool (before any work)."""
    if method not in METHODS:
        raise ParameterError("method", f"expected one of {METHODS}, got {method!r}")
    if not isinstance(unscaled, bool):
        raise ParameterError("unscaled", f"expected True or False, got {unscaled!r}")


def indices_of_K(robot, K, method: str = "closed", unscaled: bool = True) -> dict:
    """Every index of the robot at poses whose inverse Jacobian K is known (and not NaN).

    The second half of :func:`robot_indices`, for the pipeline, whose
    classification kernel builds K along with the masks (one IK per pose).

    Parameters
    ----------
    robot : Robot
    K : ndarray (..., m, n), of reachable poses without a serial singularity (n: the robot's ``dofs``)
    method, unscaled : see :func:`robot_indices`

    Returns
    -------
    dict of ndarray, shape (...)
        The indices of :func:`robot_indices` with ``parallel_singular`` and
        ``status`` (``"ok"``, ``"singular"`` or a convex solver's flag).
    """
    _check_options(method, unscaled)
    rotation, translation = columns(robot)
    out = kinetostatic_indices(K, rotation, translation, robot.characteristic_length, unscaled)
    status = out.pop("status")
    if method == "convex":
        res = kinematic_sensitivity(K, rotation, translation, method="convex", on_singular="inf")
        out.update(res)
        status = np.where(status == "ok", res.status, status)
    out.update(_errors(robot, K, out, method))
    parallel = _singular(robot, K, status, out["dexterity"])
    if parallel.any():
        for key in out:
            if key.startswith("sigma_") or key in ("manipulability", "kappa", "kappa_unscaled", *ERROR_NAMES):
                out[key] = np.where(parallel, np.inf, out[key])
        out["dexterity"] = np.where(parallel, 0.0, out["dexterity"])
        status = np.where(parallel, "singular", status)
    out.update(parallel_singular=parallel, status=status)
    return out


def robot_indices(robot, poses, method: str = "closed", unscaled: bool = True, serial_tol: float = SERIAL_TOL) -> dict:
    """theta, K, the eight sensitivities, manipulability and dexterity at each pose.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (..., n)
        The robot's ``dofs``: x, y, z [mm] (z down) and alpha [rad] (a delta3: x, y, z only).
    method : {"closed", "convex"}
        How the sensitivities are computed (see
        :func:`sensitivity.kinematic_sensitivity`); the other indices are
        closed forms either way.
    unscaled : bool
        Also compute ``kappa_unscaled`` (units mixed; a side figure).
    serial_tol : float
        Threshold of the serial-singularity flag (:data:`workspace.robots.geometry.SERIAL_TOL`).

    Returns
    -------
    dict of ndarray, shape (...) unless noted
        ``theta`` (..., m) [rad]; ``K`` (..., m, n); ``sigma_*`` [mm/rad or
        rad/rad]; ``manipulability`` [mm^3/rad^3]; ``kappa``,
        ``kappa_unscaled``, ``dexterity`` (1/kappa); ``position_error_mm`` and
        ``orientation_error_deg`` (the worst tool errors from the robot's actuator
        errors, see :func:`robot_accuracy`); masks ``reachable``,
        ``serial_singular`` (an arm and its forearm in line: K does not
        exist), ``parallel_singular`` (K loses rank), ``singular`` (either);
        ``status`` (str: ``"ok"``, ``"unreachable"``, ``"serial_singular"``,
        ``"singular"``, or a convex solver's flag).  Indices are NaN unless
        the status is ``"ok"``, except at parallel singularities where the
        sensitivities, kappa and manipulability are inf and dexterity 0.
    """
    _check_options(method, unscaled)
    X = full_poses(robot, poses)
    if _kernel_ik.HAVE_NUMBA:
        theta, K, code = _kernel_ik.run_ik(robot, X, serial_tol, want_theta=True)
        reachable = code != _kernel_ik.REACH_UNREACHABLE
        serial = code == _kernel_ik.REACH_SERIAL
    else:
        theta = inverse_kinematics(robot, X)
        K = inverse_jacobian_numpy(robot, X, serial_tol)
        reachable = ~np.isnan(theta).any(axis=-1)
        serial = reachable & np.isnan(K).any(axis=(-2, -1))
    K = own_columns(robot, K)
    out = indices_of_K(robot, K, method, unscaled)
    parallel = out["parallel_singular"]
    status = out["status"]
    if serial.any() or not reachable.all():
        status = np.array(status, dtype=object if status.dtype == object else "<U16")
        status[serial] = "serial_singular"
        status[~reachable] = "unreachable"
    out.update(
        theta=theta,
        K=K,
        reachable=reachable,
        serial_singular=serial,
        parallel_singular=parallel,
        singular=serial | parallel,
        status=status,
    )
    return out
