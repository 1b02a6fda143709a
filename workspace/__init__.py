"""The robot and its workspace, on floors that import only downwards: the helpers (this folder),
``robots`` (what a robot is), ``filters`` (what a pose passes), ``runs`` (grids and their machinery)
and ``design`` (the designer's answers).

Frame at the base centre, z down (workspace points have z > 0); lengths in
mm, angles in rad (degrees only at the user's edge, see :mod:`.units`).  The
model is docs/model.md.
"""

import importlib

#: Each public name and the module that holds it, loaded at its first use (PEP 562): ``import workspace``
#: alone loads nothing heavy, so that the console can start the workers' fork server before numpy loads
#: (workspace.runs.fork_server).
_HOMES = {
    "UsableCylinder": ".design.usable",
    "usable_cylinder": ".design.usable",
    "EmptyWorkspaceError": ".errors",
    "ParameterError": ".errors",
    "PoseError": ".errors",
    "RobotFileError": ".errors",
    "PARALLEL_EPS": ".robots.geometry",
    "SERIAL_TOL": ".robots.geometry",
    "PARALLEL_TOL": ".robots.indices",
    "ROTATION": ".robots.indices",
    "TRANSLATION": ".robots.indices",
    "Accuracy": ".robots.indices",
    "robot_accuracy": ".robots.indices",
    "robot_indices": ".robots.indices",
    "inverse_jacobian": ".robots.kinematics",
    "inverse_kinematics": ".robots.kinematics",
    "jacobians": ".robots.kinematics",
    "Robot": ".robots.robot",
}


def __getattr__(name):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home, __name__), name)
    globals()[name] = value  # the next use is a plain lookup
    return value


def __dir__():
    return sorted(set(globals()) | set(_HOMES))


__all__ = sorted(_HOMES)
