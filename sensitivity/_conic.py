"""A stacked conic program for Clarabel: many independent LP / SOCP / SDP blocks in one sparse problem.

Used by :mod:`sensitivity.convex`; it knows cones and sparse matrices, not sensitivities.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

#: Clarabel's own tolerances, well below the per-block certificate (convex.CERT_TOL).
SOLVER_TOL = 1e-10

SQRT2 = np.sqrt(2.0)


def settings():
    import clarabel

    s = clarabel.DefaultSettings()
    s.verbose = False
    # well below the certificate each block is then checked against
    s.tol_gap_abs = SOLVER_TOL
    s.tol_gap_rel = SOLVER_TOL
    s.tol_feas = SOLVER_TOL
    s.max_iter = 100
    s.chordal_decomposition_enable = False  # the PSD blocks are small and dense
    return s


class Stack:
    """Accumulates the blocks of one stacked conic program ``A x + s = b, s in K``."""

    def __init__(self):
        self.rows, self.cols, self.vals = [], [], []
        self.b, self.q, self.cones = [], [], []
        self.nvar = 0
        self.nrow = 0

    def _new_vars(self, shape) -> np.ndarray:
        count = int(np.prod(shape))
        idx = self.nvar + np.arange(count).reshape(shape)
        self.nvar += count
        return idx

    def _new_rows(self, shape) -> np.ndarray:
        count = int(np.prod(shape))
        idx = self.nrow + np.arange(count).reshape(shape)
        self.nrow += count
        return idx

    def _entries(self, r, c, v):
        r, c, v = np.broadcast_arrays(r, c, v)
        keep = v != 0
        self.rows.append(r[keep])
        self.cols.append(c[keep])
        self.vals.append(v[keep])

    def polytope_lps(self, Ks, C):
        """``max C_p . y  s.t.  -1 <= Ks y <= 1`` for each pose and each row p of C.

        Ks (N, m, n), C (N, P, n).  Returns the variables (N, P, n) and rows (N, P, 2m).
        """
        import clarabel

        N, m, n = Ks.shape
        P = C.shape[1]
        x = self._new_vars((N, P, n))
        rows = self._new_rows((N, P, 2 * m))
        blk = np.concatenate([Ks, -Ks], axis=1)[:, None, :, :]  # (N, 1, 2m, n)
        self._entries(rows[..., :, None], x[..., None, :], np.broadcast_to(blk, (N, P, 2 * m, n)))
        self.b.append(np.ones(rows.size))
        self.q.append(-C.reshape(-1))
        self.cones.append(clarabel.NonnegativeConeT(rows.size))
        return x, rows

    def ball_socps(self, Ks, C):
        """``max C_p . y  s.t.  ||Ks y||_2 <= 1``.  Returns variables (N, P, n), rows (N, P, m+1)."""
        import clarabel

        N, m, n = Ks.shape
        P = C.shape[1]
        x = self._new_vars((N, P, n))
        rows = self._new_rows((N, P, m + 1))
        self._entries(rows[..., 1:, None], x[..., None, :], np.broadcast_to(-Ks[:, None], (N, P, m, n)))
        b = np.zeros((N, P, m + 1))
        b[..., 0] = 1.0
        self.b.append(b.reshape(-1))
        self.q.append(-C.reshape(-1))
        self.cones.extend(clarabel.SecondOrderConeT(m + 1) for _ in range(N * P))
        return x, rows

    def gram_sdps(self, A, B):
        """``min t  s.t.  t A - B >= 0`` for symmetric A (positive definite), B; shapes (N, n, n).

        Returns the variables t (N,), rows (N, n(n+1)/2) and the constant svec b (N, ...).
        """
        import clarabel

        N, n, _ = A.shape
        t = self._new_vars((N,))
        iu, ju = svec_order(n)
        weight = np.where(iu == ju, 1.0, SQRT2)
        rows = self._new_rows((N, len(iu)))
        b = -B[:, iu, ju] * weight  # s = b - (-A) t = t A - B
        self._entries(rows, t[:, None], -A[:, iu, ju] * weight)
        self.b.append(b.reshape(-1))
        self.q.append(np.ones(N))
        self.cones.extend(clarabel.PSDTriangleConeT(n) for _ in range(N))
        return t, rows, b

    def solve(self):
        import clarabel

        A = sp.csc_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(self.nrow, self.nvar),
        )
        P = sp.csc_matrix((self.nvar, self.nvar))
        solver = clarabel.DefaultSolver(P, np.concatenate(self.q), A, np.concatenate(self.b), self.cones, settings())
        sol = solver.solve()
        return str(sol.status), np.asarray(sol.x), np.asarray(sol.z)


def svec_order(q: int):
    """Row/column of each entry of Clarabel's svec: the upper triangle, column by column."""
    iu, ju = [], []
    for j in range(q):
        for i in range(j + 1):
            iu.append(i)
            ju.append(j)
    return np.array(iu), np.array(ju)
