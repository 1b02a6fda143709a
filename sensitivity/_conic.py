"""A stacked conic program for Clarabel: many independent LP / SOCP / SDP blocks in one sparse problem.

Used by :mod:`sensitivity.convex`; it knows cones and sparse matrices, not sensitivities.
"""

from __future__ import annotations

import contextlib
import os

import numpy as np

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
    # kept off so that a solver can take the next stack of the same structure (Solvers.solve);
    # equilibration too: an updated solver would apply its first data's scaling to the next
    # data (measured: single-pose SDPs then end "Solved" at values off by 1e90, which the
    # certificate rejects); the blocks are scaled to order 1 already (see convex.py)
    s.presolve_enable = False
    s.input_sparse_dropzeros = False
    s.equilibrate_enable = False
    return s


class Solvers:
    """Clarabel solvers kept for stacks of the same structure (a process's own; never shared).

    Stacks of one kind and size have the same sparsity pattern and cones, so
    the next one's data replace the last one's in place (``solver.update``):
    Clarabel keeps its set-up, symbolic factorisation included, and the
    interior-point iterations are those of a fresh solve.
    """

    LIMIT = 8  # structures kept (the stacks of a run come in a few sizes)

    def __init__(self):
        self.kept: dict = {}

    def solve(self, stack):
        """Solve a :class:`Stack`: Clarabel's solution object."""
        import clarabel
        import scipy.sparse as sp  # here: only the convex programs need it (not every process's start)

        # the stack's blocks fix its structure; a solver is reused only with the same settings
        # (``settings`` is looked up here, so that a test may replace it)
        key = (tuple(stack.signature), settings)
        q, b = np.concatenate(stack.q), np.concatenate(stack.b)
        vals = np.concatenate(stack.vals)
        hit = self.kept.get(key)
        if hit is not None:
            solver, order = hit
            solver.update(q=q, A=vals[order], b=b)
        else:
            rows, cols = np.concatenate(stack.rows), np.concatenate(stack.cols)
            order = np.lexsort((rows, cols))  # the entries in the CSC order (column, then row)
            A = sp.csc_matrix((vals[order], rows[order], _indptr(cols[order], stack.nvar)), (stack.nrow, stack.nvar))
            P = sp.csc_matrix((stack.nvar, stack.nvar))
            solver = clarabel.DefaultSolver(P, q, A, b, stack.cones, settings())
            if len(self.kept) >= self.LIMIT:
                self.kept.pop(next(iter(self.kept)))
            self.kept[key] = (solver, order)
        try:
            with _rust_panics_silenced():
                return solver.solve()
        except BaseException as exc:  # Clarabel's Rust panics arrive as pyo3's PanicException
            if type(exc).__name__ != "PanicException":
                raise
            self.kept.pop(key, None)  # its state is unknown now
            return _Failed(stack.nvar, stack.nrow, f"Panic ({exc})")


def _indptr(cols, ncol) -> np.ndarray:
    """CSC column pointers of entries sorted by column."""
    return np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=ncol))]).astype(np.int64)


@contextlib.contextmanager
def _rust_panics_silenced():
    """Standard error (fd 2) to /dev/null for the length of one solve.

    With verbose off Clarabel writes nothing there, except the message (and, with
    RUST_BACKTRACE, the backtrace) of a panic, which is caught and reported as the
    pose's status instead.
    """
    try:
        saved = os.dup(2)
        null = os.open(os.devnull, os.O_WRONLY)
    except OSError:  # no standard error to redirect
        yield
        return
    try:
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


class _Failed:
    """The result of a solve that Clarabel abandoned with a panic: no solution (NaN), a status saying so."""

    def __init__(self, nvar, nrow, status):
        self.status = status.split("\n")[0][:60]
        self.x = np.full(nvar, np.nan)
        self.z = np.full(nrow, np.nan)


SOLVERS = Solvers()


class Stack:
    """Accumulates the blocks of one stacked conic program ``A x + s = b, s in K``."""

    def __init__(self):
        self.rows, self.cols, self.vals = [], [], []
        self.b, self.q, self.cones = [], [], []
        self.nvar = 0
        self.nrow = 0
        self.signature = []  # the blocks added, by kind and shape: with them the sparsity pattern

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
        # zeros kept: every stack of one kind and size then has the same sparsity pattern
        r, c, v = np.broadcast_arrays(r, c, v)
        self.rows.append(r.ravel())
        self.cols.append(c.ravel())
        self.vals.append(v.ravel())

    def polytope_lps(self, Ks, C):
        """``max C_p . y  s.t.  -1 <= Ks y <= 1`` for each pose and each row p of C.

        Ks (N, m, n), C (N, P, n).  Returns the variables (N, P, n) and rows (N, P, 2m).
        """
        import clarabel

        N, m, n = Ks.shape
        P = C.shape[1]
        self.signature.append(("lp", N, P, m, n))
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
        self.signature.append(("socp", N, P, m, n))
        x = self._new_vars((N, P, n))
        rows = self._new_rows((N, P, m + 1))
        self._entries(rows[..., 1:, None], x[..., None, :], np.broadcast_to(-Ks[:, None], (N, P, m, n)))
        b = np.zeros((N, P, m + 1))
        b[..., 0] = 1.0
        self.b.append(b.reshape(-1))
        self.q.append(-C.reshape(-1))
        self.cones.extend(clarabel.SecondOrderConeT(m + 1) for _ in range(N * P))
        return x, rows

    def statics_lps(self, A, E):
        """``max s  s.t.  A_b y = s E_b, -1 <= y <= 1`` for each block b: A (B, n, m), E (B, n).

        Returns the variables s (B,), y (B, m), the equalities' rows (B, n) and the box's rows (B, 2m).
        """
        import clarabel

        nb, n, m = A.shape
        self.signature.append(("statics", nb, n, m))
        s = self._new_vars((nb,))
        y = self._new_vars((nb, m))
        eq = self._new_rows((nb, n))
        box = self._new_rows((nb, 2 * m))
        self._entries(eq[:, :, None], y[:, None, :], A)  # A y - s E + slack = 0, slack in {0}
        self._entries(eq, s[:, None], -E)
        sign = np.concatenate([np.ones(m), -np.ones(m)])
        self._entries(box, np.concatenate([y, y], axis=1), np.broadcast_to(sign, (nb, 2 * m)))
        self.b.append(np.zeros(eq.size))
        self.b.append(np.ones(box.size))
        q = np.zeros(nb * (1 + m))
        q[:nb] = -1.0  # the s come first among this block's variables
        self.q.append(q)
        self.cones.append(clarabel.ZeroConeT(eq.size))
        self.cones.append(clarabel.NonnegativeConeT(box.size))
        return s, y, eq, box

    def gram_sdps(self, A, B):
        """``min t  s.t.  t A - B >= 0`` for symmetric A (positive definite), B; shapes (N, n, n).

        Returns the variables t (N,), rows (N, n(n+1)/2) and the constant svec b (N, ...).
        """
        import clarabel

        N, n, _ = A.shape
        self.signature.append(("sdp", N, n))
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
        sol = SOLVERS.solve(self)
        return str(sol.status), np.asarray(sol.x), np.asarray(sol.z)


def svec_order(q: int):
    """Row/column of each entry of Clarabel's svec: the upper triangle, column by column."""
    iu, ju = [], []
    for j in range(q):
        for i in range(j + 1):
            iu.append(i)
            ju.append(j)
    return np.array(iu), np.array(ju)
