"""The cost model: the CPU bound of a plan, the projection to N machines, the progress bar's clock."""

import math

import pytest

from normlab.run.cost import StepCost, cost_class, estimate, instruct_share, project, task_seconds
from normlab.run.progress import format_seconds
from normlab.sweeps.sweep import plan_tasks
from normlab.sweeps.sweep_config import sweep_from_dict


def test_the_bound_is_runs_times_steps_times_the_mixed_step_cost():
    sweep = sweep_from_dict(
        {
            "base": {"worlds": ["3x3"], "episodes": 2, "max_steps": 10, "seeds": 5},
            "grid": {"teacher": [0.25, "sensitive"]},
        }
    )
    tasks = plan_tasks(sweep)
    assert [len(t.seeds) for t in tasks] == [5, 5]
    costs = {cost_class(p, "3x3"): StepCost("3x3", 9, 0.004, 0.001, 20) for p in sweep.points}
    assert task_seconds(tasks[0], costs) == pytest.approx(5 * 2 * 10 * (0.25 * 0.004 + 0.75 * 0.001))
    p = 1 / (1 + math.exp(-2.0))  # the learner-sensitive teacher starts instructing at sigmoid(bias)
    assert instruct_share(sweep.points[1], "sensitive") == pytest.approx(p)
    plan = estimate(sweep, costs, stored=[tasks[0]])
    assert (plan["tasks"], plan["stored"], plan["to_compute"], plan["runs"]) == (2, 1, 1, 5)
    assert plan["cpu_seconds_estimate"] == pytest.approx(round(100 * (p * 0.004 + (1 - p) * 0.001), 1))


def test_projection_divides_cpu_time_over_workers_but_never_below_one_run_a_worker():
    big = project(10_000, 2000, 0.1, machines=10, cores=32)
    assert big["cpu_hours"] == pytest.approx(10_000 * 2000 * 0.1 / 3600, abs=0.1)
    assert big["wall_hours"] == pytest.approx(10_000 * 2000 * 0.1 / 320 / 3600 * 32 / 31.25, rel=0.05)
    huge = project(10, 2000, 0.1, machines=100, cores=32)  # more workers than runs: one run's time
    assert huge["wall_hours"] == pytest.approx(2000 * 0.1 / 3600, abs=0.01)
    assert project(100, 10, 1.0, 1, 2, efficiency=0.5)["wall_hours"] == pytest.approx(1000 / 3600, abs=0.01)


@pytest.mark.parametrize("s, text", [(5, "5s"), (65, "1m05s"), (7260, "2h01m"), (90000, "1d01h")])
def test_time_left_reads_as_people_write_it(s, text):
    assert format_seconds(s) == text
