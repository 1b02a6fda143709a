"""Test data: poses over the paper robot's workspace and well-conditioned random K."""

import numpy as np

from workspace.filters.classify import classify


def random_poses(rng, n, robot=None, reachable_only=True):
    """Poses spread over the paper robot's workspace (x, y, z [mm], alpha [rad]).

    With ``reachable_only`` the unreachable ones are dropped (needs ``robot``).
    """
    P = np.column_stack(
        [
            rng.uniform(-450, 450, 3 * n),
            rng.uniform(-450, 450, 3 * n),
            rng.uniform(450, 1050, 3 * n),
            rng.uniform(-np.pi / 2, np.pi / 2, 3 * n),
        ]
    )
    if reachable_only:
        ok = ~np.isnan(robot.ik(P)).any(axis=-1)
        P = P[ok]
    return P[:n]


def random_K(rng, shape, m, n, cond=20.0):
    """K = U diag(s) V^T with singular values log-spread over [1/cond, 1], shape (*shape, m, n).

    Columns are then scaled like a robot's (translation ~1e-3 rad/mm,
    rotation ~0.1 rad/rad) so that unit mixing is exercised.
    """
    size = int(np.prod(shape))
    U = np.linalg.qr(rng.normal(size=(size, m, m)))[0][..., :n]
    V = np.linalg.qr(rng.normal(size=(size, n, n)))[0]
    s = np.exp(rng.uniform(np.log(1.0 / cond), 0.0, size=(size, n)))
    K = (U * s[:, None, :]) @ V
    col = np.where(np.arange(n) == n - 1, 0.1, 1e-3)
    return (K * col).reshape(tuple(shape) + (m, n))


def starve_clarabel(monkeypatch):
    """Let Clarabel take 2 iterations only: no program can finish (every pose a solver failure).

    Returns the real settings factory, to put back within the test if need be.
    """
    from sensitivity import _conic

    real = _conic.settings

    def starved():
        s = real()
        s.max_iter = 2
        return s

    monkeypatch.setattr(_conic, "settings", starved)
    return real


def usable_set(mask: np.ndarray, step: float = 10.0):
    """A UsableSet on a grid of ``step`` [mm] whose usable mask is ``mask`` (z, y, x); errors 0.01 mm.

    The grid is centred on the axis in x and y, its layers from z = 500 mm down.
    """
    from workspace.design.usable_set import UsableSet
    from workspace.runs.grid import Grid

    nz, ny, nx = mask.shape
    grid = Grid(
        step,
        step * (np.arange(nx) - nx // 2),
        step * (np.arange(ny) - ny // 2),
        500 + step * np.arange(nz),
        np.array([0.0]),
    )
    acc = UsableSet(grid)
    acc.usable[:] = mask
    acc.passing[:] = mask  # nothing was left uncertified
    acc.worst[:] = np.where(mask, 0.01, np.nan)
    acc.count[:] = 1
    return acc


def cylinder_points(cyl, robot, grow_r=0.0, grow_h=0.0):
    """The grid points of a cylinder (or of one a little wider or taller at the same centre)."""
    s = cyl.step_mm
    cx, cy = cyl.center_mm
    r = cyl.diameter_mm / 2 + grow_r
    z = np.arange(cyl.z_top_mm, cyl.z_bottom_mm + grow_h + s / 2, s)
    k = int(np.ceil(r / s)) + 1
    xs, ys = cx + s * np.arange(-k, k + 1), cy + s * np.arange(-k, k + 1)
    Z, Y, X = np.meshgrid(z, ys, xs, indexing="ij")
    inside = (X - cx) ** 2 + (Y - cy) ** 2 <= r**2 + 1e-6
    return np.column_stack([X[inside], Y[inside], Z[inside]])


def usable_pose_by_pose(robot, pts, alpha_deg, max_error, max_rotation_deg=None):
    """docs/model.md section 13 at each point: collision-free, regular and within the bounds at every rotation.

    The errors are the larger of the first-order ones and forward kinematics' at the corners of the
    actuator-error box; a pose where a corner has no pose is within no bound.
    """
    from workspace.robots.forward import nonlinear_errors

    ok = np.ones(len(pts), dtype=bool)
    for a in np.radians(alpha_deg):
        P = np.column_stack([pts, np.full(len(pts), a)])
        free = classify(robot, P)["collision_free"]
        ind = robot.indices(P)
        nl = nonlinear_errors(robot, P)
        ok &= free & ~ind["singular"]
        for bound, first, exact in (
            (max_error, ind["position_error_mm"], nl.position_error_mm),
            (max_rotation_deg, ind["orientation_error_deg"], nl.orientation_error_deg),
        ):
            if bound is not None:
                ok &= nl.solved & (np.maximum(first, np.nan_to_num(exact, nan=np.inf)) <= bound)
    return ok


def task_doc(**changes):
    """The small synthesis task of the tests (two arm lengths, two rotations, 80 mm); ``changes`` by dotted path
    (``"task.step_mm": 40.0``; None removes the key)."""
    doc = {
        "robot": "paper",
        "vary": {"upper_arm_mm": [300.0, 450.0], "forearm_mm": [700.0, 900.0]},
        "task": {"alpha_deg": [0.0, 45.0], "max_position_error_mm": 1.0, "step_mm": 80.0},
        "objectives": {"maximize": ["usable_volume_l"], "minimize": ["footprint_mm"]},
        "search": {"population": 6, "generations": 3},
    }
    for path, value in changes.items():
        section, _, key = path.rpartition(".")
        table = doc[section] if section else doc
        if value is None:
            del table[key]
        else:
            table[key] = value
    return doc


def record_bars(monkeypatch) -> list:
    """The quiet asked of each progress bar the executor opens, recorded as it opens them (the bar itself is
    still made by the executor's own function)."""
    from workspace.runs import executor

    asked, real = [], executor._progress

    def progress(total, quiet, *args, **kw):
        asked.append(quiet)
        return real(total, quiet, *args, **kw)

    monkeypatch.setattr(executor, "_progress", progress)
    return asked


def record_run(monkeypatch, module, functions=False) -> list:
    """Replace ``module.run`` (the executor, as the module imported it) by one that records each call's keyword
    arguments (where and how visibly it was asked to evaluate) and evaluates the chunks here, in turn; returns the
    list the records go to. ``functions``: each record is (the function it was given, those keywords)."""
    from workspace.runs.executor import run

    calls = []

    def recording(fn, chunks, sink, **kw):
        calls.append((fn, kw) if functions else kw)
        run(fn, chunks, sink, workers=1, quiet=True)

    monkeypatch.setattr(module, "run", recording)
    return calls
