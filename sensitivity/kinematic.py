"""The kinematic sensitivities (Cardou, Bouchard, Gosselin 2010): one entry point."""

from __future__ import annotations

import numpy as np

from . import _kernel_square
from ._validate import SIGMA_KEYS, actuator_weights, as_jacobians, choice, index_sets, weighted
from .closed import closed_kernel, closed_numpy, kernel_values, use_kernel
from .errors import RankDeficientError, SensitivityError
from .result import SINGULAR, SensitivityResult, status_from_codes, status_from_masks

METHODS = ("closed", "convex")


def kinematic_sensitivity(
    K, rotation, translation, method: str = "closed", on_singular: str = "raise", actuator_error=None
) -> SensitivityResult:
    """All kinematic sensitivities of a stack of inverse Jacobians.

    ``sigma_{p,c,f} = max ||p||_f  s.t. ||K x||_c <= 1`` (rotation free) and
    ``sigma_{r,c,f} = max ||phi||_f  s.t. ||K x||_c <= 1`` (translation free),
    for c, f in {2, inf}.  Only actuator errors compatible with the chains
    (``delta_theta = K delta_x``) are allowed.

    Parameters
    ----------
    K : array_like, shape (..., m, n), m >= n
        Inverse Jacobian, ``thetadot = K xdot``; a single (m, n) matrix gives
        scalar results.  NaN entries mark missing poses (NaN out, status
        ``"nan_input"``).
    rotation, translation : lists of column indices
        The rotational (rad) and translational (mm) platform coordinates; they
        partition ``0 .. n-1`` (either may be empty).
    method : {"closed", "convex"}
        ``"closed"``: closed forms (any m for the 2-norm cases, vertex
        enumeration for c = inf).  ``"convex"``: LP / SOCP / SDP solved with
        Clarabel, with (inf, 2) by vertex enumeration.  They agree to 1e-7.
    on_singular : {"raise", "inf"}
        A K not of full column rank raises :class:`RankDeficientError`, or is
        flagged ``"singular"`` with every sigma ``inf``.
    actuator_error : None, float or array_like (m,) [rad]
        The bound e_i on each actuator's error (one number for all).  Each
        actuator is then bounded by its own: ``|dtheta_i| <= e_i`` for c = inf,
        ``||dtheta / e||_2 <= 1`` for c = 2, and the sigma are the worst platform
        errors themselves (mm and rad), not per radian.  None (default): per
        radian of actuator error.

    Returns
    -------
    SensitivityResult
        Mapping ``sigma_{p|r}_{2|inf}_{2|inf}`` -> ndarray (...), in mm/rad
        (p) and rad/rad (r) when K is in rad/mm and rad/rad (mm and rad with
        ``actuator_error``); ``.status`` per pose.  The ``sigma_r_*`` (``sigma_p_*``) keys are absent when
        ``rotation`` (``translation``) is empty.
    """
    K = as_jacobians(K)
    rot, trans = index_sets(K.shape[-1], rotation, translation)
    K = weighted(K, actuator_weights(actuator_error, K.shape[-2]))
    choice(method, "method", METHODS)
    choice(on_singular, "on_singular", ("raise", "inf"))
    if method == "convex":
        from .convex import convex_values

        values, status = convex_values(K, rot, trans)
    else:
        values, nan, singular = (closed_kernel if use_kernel(K) else closed_numpy)(K, rot, trans)
        status = status_from_masks(nan, singular)
    if on_singular == "raise" and (status == SINGULAR).any():
        where = np.argwhere(status == SINGULAR)
        at = f" at batch index {tuple(int(i) for i in where[0])}" if where.shape[1] else ""
        raise RankDeficientError(
            f"`K` is not of full column rank{at} (a parallel singularity); "
            "pass on_singular='inf' to flag such poses instead"
        )
    ordered = {k: values[k] for k in SIGMA_KEYS if k in values}
    return SensitivityResult(ordered, status, method)


def kinetostatic_indices(K, rotation, translation, length: float, unscaled: bool = True) -> dict:
    """Every closed-form index of a stack of K in one pass (the sweep's fast path).

    Parameters
    ----------
    K : array_like, shape (..., m, n)
    rotation, translation : lists of column indices
    length : float, characteristic length L [mm] of the dexterity
    unscaled : bool
        Also compute ``kappa_unscaled`` (kappa with units mixed, a side figure).

    Returns
    -------
    dict
        The eight ``sigma_*`` (or those that apply), ``manipulability``,
        ``kappa`` (homogenised with L), ``kappa_unscaled``, ``dexterity``
        (1/kappa), each ndarray (...); ``status`` (str, ...).  Singular poses
        have sigma, kappa and manipulability ``inf`` and dexterity 0.
    """
    from .indices import _colscale, condition_number, manipulability

    K = as_jacobians(K)
    rot, trans = index_sets(K.shape[-1], rotation, translation)
    if not isinstance(unscaled, bool):
        raise SensitivityError(f"`unscaled` must be True or False; got {unscaled!r}")
    n = K.shape[-1]
    scale = _colscale(n, rot, length)
    kappa_unscaled = None
    if use_kernel(K):
        # kappa with and without L in the same pass: one inverse per pose
        res = _kernel_square.run_square(K, rot, trans, scale, True, True, np.ones(n) if unscaled else None)
        values, manip, kappa = kernel_values(res.sigma, rot, trans), res.manipulability, res.kappa
        status = status_from_codes(res.status)
        kappa_unscaled = res.kappa2
    else:
        res = kinematic_sensitivity(K, rot, trans, on_singular="inf")
        values, status = dict(res), res.status
        manip = manipulability(K)
        kappa = condition_number(K, rot, length)
    out = dict(values)
    out["manipulability"] = manip
    out["kappa"] = kappa
    if unscaled:
        out["kappa_unscaled"] = condition_number(K, rot, 1.0) if kappa_unscaled is None else kappa_unscaled
    out["dexterity"] = 1.0 / kappa
    out["status"] = status
    return out
