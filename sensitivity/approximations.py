"""The SVD shortcuts most papers use instead of the exact sensitivities.

``J`` is ``K^-1`` for square K and the least-squares inverse ``K^+`` otherwise
(``K^+ K = I``, so ``x = K^+ theta`` for every theta compatible with the
chains).  ``J_p``, ``J_r`` are its translational / rotational rows.

==================  ===========================  =====================  =========
name                formula                      held against           kind
==================  ===========================  =====================  =========
``svd_J``           sigma_max(J), units mixed    sigma_p_2_2            none
``svd_Jp``          sigma_max(J_p)               sigma_p_inf_2, _inf    can under
``norm2_Jr``        ||J_r||_2 (sigma_max(J_r))   sigma_r_inf_2, _inf    can under
``sqrt_m_svd_Jp``   sqrt(m) sigma_max(J_p)       sigma_p_inf_2          upper bound
``abs_Jp_sum``      || |J_p| 1 ||_2              sigma_p_inf_2          upper bound
==================  ===========================  =====================  =========
"""

from __future__ import annotations

import numpy as np

from ._validate import as_jacobians, index_sets, nan_and_rank

#: For each approximation: the exact sensitivities it stands in for, and
#: whether it is a guaranteed upper bound on them (True) or may under-estimate.
APPROXIMATES = {
    "svd_J": (("sigma_p_2_2",), False),
    "svd_Jp": (("sigma_p_inf_2", "sigma_p_inf_inf"), False),
    "norm2_Jr": (("sigma_r_inf_2", "sigma_r_inf_inf"), False),
    "sqrt_m_svd_Jp": (("sigma_p_inf_2",), True),
    "abs_Jp_sum": (("sigma_p_inf_2",), True),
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
