"""mre.bound (issue 22 §7): the clairvoyant current schedule as a SimulationResult with its
schedule. Short records (a few seconds) and small solver budgets, so it runs in seconds."""

import json
import threading

import numpy as np
import pytest

import mre
from mre._mre import _config_json

# A short piece of El Centro with a strong pulse in it (s), and a budget that stops on
# iterations, not on time, so results are reproducible.
DURATION_S = 3.0
BUDGET = dict(max_iter=25, max_time_s=60.0)


@pytest.fixture(scope="module")
def j2_bound():
    return mre.bound("elcentro", objective="j2", duration=DURATION_S, **BUDGET)


def _j2(result):
    return max(result.summary["rms_abs_accel_mps2"])


def _j1(result):
    return max(result.summary["peak_abs_accel_mps2"])


def test_bound_is_a_simulation_result_with_its_schedule(j2_bound):
    r = j2_bound
    assert isinstance(r, mre.SimulationResult)
    assert isinstance(r.schedule, mre.Schedule)
    assert r.controller == "clairvoyant-j2"
    s = r.schedule
    assert s.objective == "j2" and s.best_start == "best-constant"
    assert s.t.shape == s.commanded.shape == s.applied.shape
    assert s.t.shape[0] == pytest.approx(DURATION_S / s.ts, abs=1.0)
    assert np.allclose(np.diff(s.t), s.ts)
    # Ordinary runs carry no schedule.
    assert mre.simulate(controller="passive", duration=1.0).schedule is None


def test_j2_is_no_worse_than_the_best_constant(j2_bound):
    best = j2_bound.schedule.best_constant["j2"]
    # The bound starts from that constant and keeps its best point.
    assert _j2(j2_bound) <= best["j2"] * (1 + 1e-12)
    # And it does improve on it: 25 iterations on these 3 s reach about 0.80 x.
    assert _j2(j2_bound) < 0.9 * best["j2"]
    # An independent run of that constant current gives the same reference J2.
    passive = mre.simulate("elcentro", controller="passive", current_a=best["current_a"],
                           duration=DURATION_S)
    assert _j2(passive) == pytest.approx(best["j2"], rel=1e-9)
    # The per-index references: each is the best for its own index.
    b1 = j2_bound.schedule.best_constant["j1"]
    assert b1["j1"] <= best["j1"] and best["j2"] <= b1["j2"]


def test_the_schedule_respects_the_box_and_the_clamp(j2_bound):
    s = j2_bound.schedule
    i_max = json.loads(_config_json(None))["limits"]["i_max"]
    for u in (s.commanded, s.applied):
        assert np.all(u >= 0.0) and np.all(u <= i_max + 1e-12)
    assert np.all(s.applied <= s.commanded + 1e-12)
    # The replayed run's current holds each applied value over its period.
    step = int(round(s.ts / (j2_bound.time[1] - j2_bound.time[0])))
    k = min(len(s.applied), (j2_bound.n_steps - 1) // step)
    assert np.allclose(j2_bound.current[: k * step : step], s.applied[:k], atol=1e-12)


def test_j1_objective_and_mix_report_against_their_references():
    r = mre.bound("elcentro", objective="j1", duration=DURATION_S, **BUDGET)
    assert r.controller == "clairvoyant-j1"
    assert _j1(r) <= r.schedule.best_constant["j1"]["j1"] * (1 + 1e-12)
    assert r.schedule.ratio("j1", _j1(r)) <= 1 + 1e-12
    m = mre.bound("elcentro", objective="mix", weights=(1.0, 0.5), duration=DURATION_S,
                  max_iter=5, max_time_s=60.0)
    assert m.controller == "clairvoyant-mix"
    assert [st["start"] for st in m.schedule.starts] == ["best-constant"]


def test_the_same_inputs_give_the_same_schedule(j2_bound):
    again = mre.bound("elcentro", objective="j2", duration=DURATION_S, **BUDGET)
    assert np.array_equal(again.schedule.commanded, j2_bound.schedule.commanded)
    assert _j2(again) == _j2(j2_bound)


def test_other_threads_run_while_a_bound_computes():
    # The GIL is released: a Python thread keeps counting during the call.
    done = threading.Event()
    ticks = []

    def count():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        mre.bound("elcentro", duration=DURATION_S, **BUDGET)
    finally:
        done.set()
        t.join()
    assert len(ticks) > 1


@pytest.mark.parametrize("kwargs, name", [
    (dict(objective=2), "objective"),
    (dict(max_time_s="long"), "max_time_s"),
    (dict(max_iter=2.5), "max_iter"),
    (dict(rate_penalty="none"), "rate_penalty"),
    (dict(starts="best-constant"), "starts"),
    (dict(starts=[1, 2]), "starts"),
    (dict(weights="1,1", objective="mix"), "weights"),
    (dict(record=3.0), "record"),
])
def test_wrong_types_raise_type_error_naming_the_argument(kwargs, name):
    kwargs = {"duration": 1.0, **kwargs}
    record = kwargs.pop("record", "elcentro")
    with pytest.raises(TypeError, match=name):
        mre.bound(record, **kwargs)


def test_a_bad_objective_is_named():
    # The other refusals are in the bad-input catalogue (tests/bad_inputs/python.cases).
    with pytest.raises(mre.MreError, match="objective `j3`"):
        mre.bound("elcentro", objective="j3", duration=1.0)


def test_a_bound_result_pickles_with_its_schedule(j2_bound):
    # Needed to return it from a Dask worker (client.map(mre.bound, ...)).
    import pickle

    back = pickle.loads(pickle.dumps(j2_bound))
    assert np.array_equal(back.schedule.applied, j2_bound.schedule.applied)
    assert back.schedule.best_constant == j2_bound.schedule.best_constant
    assert back.summary == j2_bound.summary
