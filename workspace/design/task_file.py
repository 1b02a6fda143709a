"""The task file of a dimensional synthesis (TOML): what may vary, what the task needs, what to optimise.

:func:`load_task` reads and checks it; every error is one line naming the
field (``task file: `vary.forearm_mm`: expected ...``).  The layout is in the
README; the variables and objectives it may name are those of
:mod:`workspace.design.candidate`.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError, TaskFileError
from ..motion.pick_place import DEFAULT_PAYLOAD_KG
from ..robots.architecture import DEFAULT as DEFAULT_ARCHITECTURE
from ..robots.architecture import architecture
from ..robots.dynamics import PAYLOAD_RANGE_KG
from ..robots.robot import Robot
from ..toml_file import read_toml, unknown_key
from .belt import belt_pick_height
from .candidate import GROWN, OBJECTIVES, ROTATION_OBJECTIVES, TASK_OBJECTIVES, VARIABLES, own_variables
from .evaluation import CAPABILITY_OBJECTIVES, CYCLE_OBJECTIVES
from .task_cylinder import TaskCylinder, task_cylinder
from .task_objectives import check_objectives
from .task_sizes import check_sizes

#: The keys of each table, and whether they are required.
LAYOUT = {
    None: {"robot": False},
    "vary": {name: False for name in VARIABLES},
    "task": {
        "alpha_deg": False,  # required of a robot whose platform turns (checked with the template)
        "max_position_error_mm": False,
        "max_orientation_error_deg": False,
        "step_mm": False,
        "min_diameter_mm": False,
        "min_height_mm": False,
        "anchor": False,
        "cylinder": False,
        "payload_kg": False,
    },
    "objectives": {"maximize": False, "minimize": False},
    "search": {"population": False, "generations": False},
}
DEFAULT_STEP_MM = 40.0
DEFAULT_POPULATION = 40
DEFAULT_GENERATIONS = 30


@dataclass(frozen=True)
class Task:
    """A checked task.

    Attributes
    ----------
    template : the robot document (TOML layout, mm and degrees) that the designs start from
    template_name : "paper" or the robot file's path, as the task file gives it
    vary : ((variable, min, max), ...) in the file's order, units of :data:`VARIABLES`
    alpha_deg : rotations the tool needs at every point [deg]
    max_position_error_mm, max_orientation_error_deg : accuracy required (None: no bound)
    step_mm : grid step of the search [mm]
    min_diameter_mm, min_height_mm : constraints on the usable cylinder (None: none)
    objectives : ((name, "max" | "min"), ...)
    population, generations : NSGA-II's sizes
    cylinder : the fixed task cylinder the designs are measured on (None: none; the objectives are then
        those of the grown usable cylinder)
    anchor : where the grown cylinder stands: "none" (anywhere) or "belt" (its deepest layer the grid layer at
        the pick height)
    payload_kg : the standard cycle's payload [kg] (``cycle_time_s``)
    """

    template: dict
    template_name: str
    vary: tuple
    alpha_deg: tuple
    max_position_error_mm: float | None
    max_orientation_error_deg: float | None
    step_mm: float
    min_diameter_mm: float | None
    min_height_mm: float | None
    objectives: tuple
    population: int
    generations: int
    cylinder: TaskCylinder | None = None
    anchor: str = "none"
    payload_kg: float = DEFAULT_PAYLOAD_KG

    @property
    def names(self) -> list[str]:
        """The design variables, in order."""
        return [v[0] for v in self.vary]

    @property
    def lower(self) -> list[float]:
        return [v[1] for v in self.vary]

    @property
    def upper(self) -> list[float]:
        return [v[2] for v in self.vary]

    def constraints(self) -> list[tuple[str, float]]:
        """The cylinder constraints given: [(objective name, minimum)]."""
        out = []
        if self.min_diameter_mm is not None:
            out.append(("diameter_mm", self.min_diameter_mm))
        if self.min_height_mm is not None:
            out.append(("height_mm", self.min_height_mm))
        return out

    def grows_cylinder(self) -> bool:
        """Whether an evaluation needs the grown usable cylinder: always without a task cylinder; with one,
        only when an objective or a minimum size is the grown cylinder's."""
        if self.cylinder is None:
            return True  # (its capability objectives, too, are the grown cylinder's; with one, the task's)
        return bool(self.constraints()) or any(n in GROWN for n, _ in self.objectives)

    def measured_capability(self) -> list:
        """The objectives of CAPABILITY_OBJECTIVES the task asks for (measured on the grown cylinder)."""
        return [n for n, _ in self.objectives if n in CAPABILITY_OBJECTIVES]

    def measures_cycle(self) -> bool:
        """Whether an evaluation times the standard cycle (an objective is one of CYCLE_OBJECTIVES)."""
        return any(n in CYCLE_OBJECTIVES for n, _ in self.objectives)

    def needs_whole_set(self) -> bool:
        """Whether an evaluation needs the whole usable set (its volume is an objective), not only its cylinder."""
        return any(n == "usable_volume_l" for n, _ in self.objectives)

    def reported(self) -> list[str]:
        """The values of OBJECTIVES that the task's evaluations measure (the others are always NaN), in order."""
        asked = (*CYCLE_OBJECTIVES, *CAPABILITY_OBJECTIVES)
        sizes = [n for n in OBJECTIVES if n not in GROWN + TASK_OBJECTIVES + asked]
        sizes += (list(CYCLE_OBJECTIVES) if self.measures_cycle() else []) + self.measured_capability()
        grown = [n for n in GROWN if n != "usable_volume_l" or self.needs_whole_set()] if self.grows_cylinder() else []
        task = list(TASK_OBJECTIVES) if self.cylinder is not None else []
        if not self.turns:  # a platform that does not turn has no rotation error to report (absent, not NaN)
            task = [n for n in task if n not in ROTATION_OBJECTIVES]
        return [n for n in OBJECTIVES if n in grown + sizes + task]

    @property
    def turns(self) -> bool:
        """Whether the template's platform turns (a delta3's does not: its task has the one rotation 0)."""
        return architecture(self.template.get("architecture", DEFAULT_ARCHITECTURE)).turns

    def evaluation_identity(self) -> dict:
        """What an evaluation depends on besides the design and the step: the template, the variables'
        order and the task's needs.  Not the ranges, the search's sizes or the objectives beyond what they
        decide is measured (the grown cylinder beside a task cylinder, the whole usable set for
        ``usable_volume_l``), so a longer search, or another choice of objectives that measures the same, in
        the same folder reuses every saved evaluation."""
        return {
            "template": self.template,
            "variables": self.names,
            "alpha_deg": list(self.alpha_deg),
            "max_position_error_mm": self.max_position_error_mm,
            "max_orientation_error_deg": self.max_orientation_error_deg,
            "min_diameter_mm": self.min_diameter_mm,
            "min_height_mm": self.min_height_mm,
            "anchor": self.anchor,
            **({} if self.cylinder is None else {"cylinder": self.cylinder.to_dict(), "grown": self.grows_cylinder()}),
            "whole_set": self.needs_whole_set(),
            # a search that times the cycle measures more (a search that does not keeps the identity it had)
            **({"cycle_payload_kg": self.payload_kg} if self.measures_cycle() else {}),
            **({"capability": self.measured_capability()} if self.measured_capability() else {}),
        }

    def to_dict(self) -> dict:
        """The task as a JSON-ready dict (summary.json); a platform that does not turn has no rotation keys."""
        doc = {
            "template": self.template,
            "template_name": self.template_name,
            "vary": [list(v) for v in self.vary],
            "alpha_deg": list(self.alpha_deg),
            "max_position_error_mm": self.max_position_error_mm,
            "max_orientation_error_deg": self.max_orientation_error_deg,
            "step_mm": self.step_mm,
            "min_diameter_mm": self.min_diameter_mm,
            "min_height_mm": self.min_height_mm,
            "objectives": [list(o) for o in self.objectives],
            "population": self.population,
            "generations": self.generations,
            "cylinder": None if self.cylinder is None else self.cylinder.to_dict(),
            "anchor": self.anchor,
            **({"payload_kg": self.payload_kg} if self.measures_cycle() else {}),
        }
        if not self.turns:
            del doc["alpha_deg"], doc["max_orientation_error_deg"]
        return doc


def _fail(where: str, expected: str, got) -> None:
    raise TaskFileError(f"task file: `{where}`: expected {expected}, got {got!r}")


def _number(where, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _fail(where, "a finite number", value)
    return float(value)


def _positive(where, value) -> float | None:
    if value is None:
        return None
    v = _number(where, value)
    if v <= 0:
        _fail(where, "a positive number", value)
    return v


def _whole(where, value, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        _fail(where, f"a whole number >= {least}", value)
    return value


def _check_keys(doc: dict) -> None:
    for key, value in doc.items():
        if key in LAYOUT and key is not None:
            if not isinstance(value, dict):
                _fail(key, "a [table]", value)
            for sub in value:
                if sub not in LAYOUT[key]:
                    _unknown(f"{key}.", sub, LAYOUT[key])
        elif key not in LAYOUT[None]:
            _unknown("", key, [*LAYOUT[None], *(k for k in LAYOUT if k)])
    for section, keys in LAYOUT.items():
        table = doc if section is None else doc.get(section, {})
        for key, required in keys.items():
            if required and key not in table:
                raise TaskFileError(f"task file: missing key `{section + '.' if section else ''}{key}`")


def _unknown(where: str, key: str, known) -> None:
    unknown_key("task file", TaskFileError, where, key, known)


#: The robots a task file may name instead of a file.
BUILT_IN = {"paper": Robot.paper, "delta3": Robot.delta3}


def _template(value, base: Path) -> tuple[dict, str]:
    if value is None or value in BUILT_IN:
        name = value or "paper"
        return BUILT_IN[name]().to_dict(), name
    if not isinstance(value, str) or not value.strip():
        _fail("robot", '"paper", "delta3" or the path of a robot file', value)
    path = Path(value) if Path(value).is_absolute() else base / value
    if not path.exists() and Path(value).suffix != ".toml" and len(Path(value).parts) == 1:
        names = ", ".join(f'"{n}"' for n in BUILT_IN)
        _fail("robot", f"{names} or the path of a robot file (there is no file {str(path)!r})", value)
    try:
        robot = Robot.from_toml(path)
    except TaskFileError:
        raise
    except Exception as exc:  # the robot file's own one-line message
        raise TaskFileError(f"task file: `robot`: {exc}") from None
    return robot.to_dict(), value


def _vary(table: dict, architecture: str) -> tuple:
    if not table:
        own = own_variables(architecture)
        raise TaskFileError(f"task file: `vary`: expected at least one design variable, one of {own}")
    out = []
    for name, value in table.items():
        where = f"vary.{name}"
        if not isinstance(value, list) or len(value) != 2:
            _fail(where, "[min, max]", value)
        lo, hi = (_number(where, v) for v in value)
        if not lo < hi:
            _fail(where, "[min, max] with min < max (a fixed value belongs in the robot file)", value)
        spec = VARIABLES[name]
        if spec.only is not None and spec.only != architecture:
            own = own_variables(architecture)
            _fail(where, f"a variable of a {architecture} robot, one of {own} (a {spec.only} robot's only)", value)
        if not (spec.least <= lo and hi <= spec.most):
            _fail(where, f"values in [{spec.least:g}, {spec.most:g}] {spec.unit}", value)
        out.append((name, lo, hi))
    return tuple(out)


def _alphas(value, turns: bool) -> tuple:
    if not turns:  # a platform that does not turn has the one rotation 0
        if value is not None and value not in ([0], [0.0]):
            _fail("task.alpha_deg", "[0] or nothing (the platform of a delta3 does not turn)", value)
        return (0.0,)
    if value is None:
        raise TaskFileError("task file: missing key `task.alpha_deg` (the rotations the tool needs at every point)")
    if not isinstance(value, list) or not value:
        _fail("task.alpha_deg", "a list of angles in degrees", value)
    alphas = tuple(_number(f"task.alpha_deg[{i}]", v) + 0.0 for i, v in enumerate(value))  # -0 is 0
    if any(abs(a) > 180 for a in alphas):
        _fail("task.alpha_deg", "angles in [-180, 180] degrees", value)
    if len(set(alphas)) != len(alphas):
        _fail("task.alpha_deg", "distinct angles", value)
    return alphas


def _payload(value) -> float:
    lo, hi = PAYLOAD_RANGE_KG
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
        _fail("task.payload_kg", f"a number of kg in [{lo:g}, {hi:g}]", value)
    return float(value)


def _anchor(value) -> str:
    if value not in ("none", "belt"):
        _fail("task.anchor", '"none" or "belt"', value)
    return value


def _objectives(table: dict, turns: bool = True) -> tuple:
    own = [n for n in OBJECTIVES if turns or n not in ROTATION_OBJECTIVES]  # the names a suggestion comes from
    out = []
    for sense, key in (("max", "maximize"), ("min", "minimize")):
        names = table.get(key, [])
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            _fail(f"objectives.{key}", "a list of objective names", names)
        for name in names:
            if name not in OBJECTIVES:
                close = difflib.get_close_matches(name, own, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                _fail(f"objectives.{key}", f"names of {own}{hint}", name)
            if OBJECTIVES[name].sense != sense:
                other = OBJECTIVES[name].sense
                _fail(f"objectives.{key}", f"objectives to {key} ({name!r} is to be {other}imised)", name)
            if name in (o[0] for o in out):
                _fail(f"objectives.{key}", "each objective once", name)
            out.append((name, sense))
    if not out:
        raise TaskFileError("task file: `objectives`: expected at least one objective in `maximize` or `minimize`")
    return tuple(out)


def parse_task(doc: dict, base: Path = Path(".")) -> Task:
    """Check a parsed task document; ``base`` is where a relative robot path starts."""
    _check_keys(doc)
    template, name = _template(doc.get("robot"), base)
    task = doc["task"]
    robot = Robot.from_dict(template)
    step = _positive("task.step_mm", task.get("step_mm", DEFAULT_STEP_MM))
    search = doc.get("search", {})
    checked = Task(
        template=template,
        template_name=name,
        vary=_vary(doc.get("vary", {}), robot.architecture),
        alpha_deg=_alphas(task.get("alpha_deg"), robot.turns),
        max_position_error_mm=_positive("task.max_position_error_mm", task.get("max_position_error_mm")),
        max_orientation_error_deg=_positive("task.max_orientation_error_deg", task.get("max_orientation_error_deg")),
        step_mm=step,
        min_diameter_mm=_positive("task.min_diameter_mm", task.get("min_diameter_mm")),
        min_height_mm=_positive("task.min_height_mm", task.get("min_height_mm")),
        objectives=_objectives(doc.get("objectives", {}), robot.turns),
        population=_whole("search.population", search.get("population", DEFAULT_POPULATION), 4),
        generations=_whole("search.generations", search.get("generations", DEFAULT_GENERATIONS), 1),
        cylinder=task_cylinder(task.get("cylinder")),
        anchor=_anchor(task.get("anchor", "none")),
        payload_kg=_payload(task.get("payload_kg", DEFAULT_PAYLOAD_KG)),
    )
    check_objectives(checked, robot, task, _fail)
    if checked.anchor == "belt":
        try:  # the designs share the template's belt and tool, hence its pick height
            belt_pick_height(robot)
        except ParameterError as exc:
            raise TaskFileError(f"task file: `task.anchor`: {exc.detail}") from None
    if checked.cylinder is not None:
        try:  # the designs share the template's belt and tool, hence its pick height
            checked.cylinder.placed(robot)
        except ParameterError as exc:
            raise TaskFileError(f"task file: `task.cylinder`: {exc.detail}") from None
    check_sizes(checked, _fail)
    return checked


def load_task(path) -> Task:
    """Read and check a task file (TOML); a robot path in it is relative to the task file's folder."""
    path = Path(path)
    return parse_task(read_toml(path, "task file", TaskFileError), path.parent)
