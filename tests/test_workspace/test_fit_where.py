"""Where a fit's poses are evaluated and what its progress bar says: the executor is told the workers, the cluster
and the pool the caller gave, one bar for the samples (counting the cylinder's pieces) and none for the halvings
of the range, and none at all unless asked."""

import pytest
from helpers import record_run

from workspace import Robot
from workspace.design import fit
from workspace.design.task_cylinder import TaskCylinder

CYLINDER = TaskCylinder(200.0, 80.0)  # at the belt, on the robot's axis


@pytest.fixture
def told(monkeypatch):
    """The executor's arguments of each call, the poses still evaluated here in turn."""
    return record_run(monkeypatch, fit)


def test_the_executor_is_told_where_and_the_samples_bar_what_it_counts(told):
    client, pool = object(), object()
    got = fit.fit_cylinder(Robot.paper(), CYLINDER, (0.0, 30.0), 40.0, 0.5, workers=2, client=client, pool=pool,
                           quiet=False)  # fmt: skip
    assert got.fits and got.alpha_verified_step_deg is not None  # the range was halved: several calls
    assert len(told) > 1
    for k, kw in enumerate(told):
        assert kw.keys() == {"workers", "client", "pool", "quiet", "label", "unit"}
        assert kw["workers"] == 2 and kw["client"] is client and kw["pool"] is pool
        assert (kw["label"], kw["unit"]) == ("cylinder", "piece")
        assert kw["quiet"] is (k > 0)  # a bar for the samples, none for each halving


def test_no_bar_unless_asked(told):
    fit.fit_cylinder(Robot.paper(), CYLINDER, (0.0, 30.0), 40.0, 0.5)
    assert told and all(kw["quiet"] is True for kw in told)
    assert told[0]["workers"] == 1 and told[0]["client"] is None and told[0]["pool"] is None
