"""Property-based tests of the Python API (hypothesis): any input either works
or raises a ValueError/FileNotFoundError with a one-line message; nothing
crashes the interpreter, and a run never yields NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import mstep

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                    st.integers(min_value=-10**6, max_value=10**6))
fast = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def one_line(error: Exception) -> bool:
    return "\n" not in str(error) and str(error) != ""


@fast
@given(force=numbers, duration=numbers, heading=numbers, time=numbers)
def test_any_push_runs_or_is_refused(force, duration, heading, time):
    valid = all(math.isfinite(v) for v in (force, duration, heading, time)) and force >= 0 \
        and duration >= 0 and 0 <= time < 0.03  # a push after the run's end never happens
    try:
        result = mstep.push(force, duration, heading, time=time, sim_time=0.03)
    except ValueError as e:
        assert not valid, e
        assert one_line(e)
        return
    assert valid
    # A push too strong for the simulation ends the run as soon as MuJoCo finds
    # it unstable; any other run goes the whole way.
    if result.summary.fall_reason == "simulation unstable":
        assert result.log.ticks <= 30 and result.summary.fell
        assert result.summary.unstable and not result.summary.upright
    else:
        assert result.log.ticks == 30
        assert not result.summary.unstable
    numeric = [c for c in result.log.columns if c not in ("phase", "swing_foot")]
    # Values that exist are finite: NaN only marks "no value" columns.
    for name in ("com_x", "com_z", "l_x", "k_z", "root_residual", "ldot_a_z"):
        assert np.all(np.isfinite(result.log[name])), name
    assert len(numeric) == len(result.log.columns) - 2


keys = st.sampled_from(["stepping.alpha", "stepping.l0", "momentum.gamma_lp", "tasks.swing_kp",
                        "contact.friction", "stepping.land_on_ground", "balance_priority",
                        "stepping.no_such_key", "nothing", "stepping", "stepping.trigger.d_l",
                        "", ".", "stepping..alpha"])
values = st.one_of(numbers, st.booleans(), st.text(max_size=8),
                   st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=4))


@fast
@given(key=keys, value=values)
def test_any_override_loads_or_is_refused_on_one_line(key, value):
    try:
        config = mstep.load_config(overrides={key: value})
    except ValueError as e:
        assert one_line(e)
        return
    assert "stepping:" in config.to_yaml()


@fast
@given(sim_time=st.floats(min_value=0.01, max_value=100), force=st.floats(0, 500),
       duration=st.floats(0, 2), heading=st.floats(-720, 720), time=st.floats(0, 10),
       stepping=st.booleans(), avoidance=st.booleans(),
       priority=st.sampled_from([None, "linear", "angular"]))
def test_scenarios_survive_the_yaml_round_trip(tmp_path_factory, sim_time, force, duration,
                                               heading, time, stepping, avoidance, priority):
    assume(time < sim_time)  # a push after the run's end is refused
    scenario = mstep.Scenario(sim_time=sim_time, pushes=[mstep.Push(force, duration, heading, time)],
                              stepping=stepping, collision_avoidance=avoidance, priority=priority)
    path = tmp_path_factory.mktemp("yaml") / "s.yaml"
    path.write_text(scenario.to_yaml())
    again = mstep.Scenario.load(path)
    # Saved files are exactly what ran: every number reads back as the same double.
    assert again.sim_time == sim_time
    p, q = scenario.pushes[0], again.pushes[0]
    for name in ("force", "duration", "heading_deg", "time"):
        assert getattr(q, name) == getattr(p, name), name
    assert (again.stepping, again.collision_avoidance, again.priority) == (stepping, avoidance,
                                                                          priority)
