r"""The SVD shortcuts most papers use instead of the exact sensitivities.

``J`` is ``K^-1`` for square K and the least-squares inverse ``K^+`` otherwise
(``K^+ K = I``, so ``x = K^+ theta`` for every theta compatible with the
chains).  ``J_p``, ``J_r`` are its translational / rotational rows.

==================  ===========================  =====================  ===========
name                formula                      held against           kind
==================  ===========================  =====================  ===========
``svd_J``           sigma_max(J), units mixed    sigma_p_2_2            upper bound
``svd_Jp``          sigma_max(J_p)               sigma_p_inf_2          lower bound
\                                               sigma_p_inf_inf        neither
``norm2_Jr``        ||J_r||_2 (sigma_max(J_r))   sigma_r_inf_2, _inf    lower bound
``sqrt_m_svd_Jp``   sqrt(m) sigma_max(J_p)       sigma_p_inf_2          upper bound
``abs_Jp_sum``      || |J_p| 1 ||_2              sigma_p_inf_2          upper bound
==================  ===========================  =====================  ===========

Why.  sigma_p_2_2 = sigma_max(J_p), and J_p is rows of J, so sigma_max(J) is at
least it (a bound of mixed units, mm and rad).  The unit 2-ball of joint
errors lies in the unit box, so a sensitivity posed on the ball is at most the
one posed on the box with the same objective norm: svd_Jp = sigma_p_2_2 <=
sigma_p_inf_2, and norm2_Jr = sigma_r_2_2 <= sigma_r_inf_2 = sigma_r_inf_inf
(one rotation: both objective norms are |.|).  Against sigma_p_inf_inf (the
box, the largest single coordinate) svd_Jp falls on either side: J_p rows
(1, .1, 0, 0), (1, 0, .1, 0), (1, 0, 0, .1) with J_r = e4 give svd_Jp = 1.735
against 1.1, and J_p rows (1, 1, 0, 0), (1, -1, 0, 0), (0, 0, 1, 0) give
sqrt(2) against 2.  The box lies in the ball of radius sqrt(m), so sqrt(m)
svd_Jp >= sigma_p_inf_2; and || |J_p| 1 ||_2 takes each row's worst case on its
own, at least the joint one.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_jacobians, index_sets, nan_and_rank

#: Kinds of approximation: what holds between it and the exact value at every pose.
UPPER, LOWER, NEITHER = "upper bound", "lower bound", "neither"

#: For each approximation: the exact sensitivities it stands in for, and the kind it is of each.
APPROXIMATES = {
    "svd_J": {"sigma_p_2_2": UPPER},
    "svd_Jp": {"sigma_p_inf_2": LOWER, "sigma_p_inf_inf": NEITHER},
    "norm2_Jr": {"sigma_r_inf_2": LOWER, "sigma_r_inf_inf": LOWER},
    "sqrt_m_svd_Jp": {"sigma_p_inf_2": UPPER},
    "abs_Jp_sum": {"sigma_p_inf_2": UPPER},
}


def svd_approximations(K, rotation, translation) -> dict:
    """Every SVD shortcut of docs/model.md, by name (see the module table).

    Parameters
    ----------
    K : array_like, shape (..., m, n)
        Inverse Jacobian, ``thetadot = K xdot`` [rad/mm, rad/rad].
    rotation, translation : lists of column indices

    Returns
    -------
    dict name -> ndarray, shape (...)
        In mm/rad for the translational ones, rad/rad for ``norm2_Jr``, mixed
        for ``svd_J``.  NaN where K has NaN, inf where it is singular.
    """
    K = as_jacobians(K)
    rot, trans = index_sets(K.shape[-1], rotation, translation)
    m = K.shape[-2]
    nan, singular, Kc = nan_and_rank(K)
    J = np.linalg.pinv(Kc) if m > K.shape[-1] else np.linalg.inv(Kc)
    out = {"svd_J": np.linalg.norm(J, ord=2, axis=(-2, -1))}
    if len(trans):
        Jp = J[..., trans, :]
        svd_jp = np.linalg.norm(Jp, ord=2, axis=(-2, -1))
        out["svd_Jp"] = svd_jp
        out["sqrt_m_svd_Jp"] = np.sqrt(m) * svd_jp
        out["abs_Jp_sum"] = np.linalg.norm(np.abs(Jp).sum(-1), axis=-1)
    if len(rot):
        out["norm2_Jr"] = np.linalg.norm(J[..., rot, :], ord=2, axis=(-2, -1))
    return {k: np.where(nan, np.nan, np.where(singular, np.inf, v)) for k, v in out.items()}
