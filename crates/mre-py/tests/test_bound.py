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


# ---- the solver's settings reach it, every start's convergence, the notebook view (h30f)

FEW = dict(max_iter=4, max_time_s=600.0, duration=1.0)


def _evaluations(result):
    return result.schedule.starts[0]["simulations"]


def test_coarse_blocks_reach_the_solver_and_are_recorded():
    fine = mre.bound("elcentro", coarse_blocks=[1], **FEW)
    coarse = mre.bound("elcentro", coarse_blocks=(4, 1), **FEW)
    default = mre.bound("elcentro", **FEW)
    assert fine.schedule.settings["coarse_blocks"] == [1]
    assert coarse.schedule.settings["coarse_blocks"] == [4, 1]
    assert default.schedule.settings["coarse_blocks"] == [16, 4, 1]
    # An iteration limit per level: each level adds its evaluations.
    assert _evaluations(fine) < _evaluations(coarse) < _evaluations(default)
    # Every setting is recorded, as in the CLI's bound.json.
    s = fine.schedule.settings
    assert s["max_iter"] == 4 and s["max_time_s"] == 600.0 and s["starts"] == ["best-constant"]
    for key in ("rate_penalty", "pg_tol_a", "lbfgs_memory", "j1_scales", "j2_sharpness"):
        assert key in s, key


def test_lbfgs_memory_reaches_the_solver_and_is_recorded():
    a = mre.bound("elcentro", coarse_blocks=[1], **FEW)
    b = mre.bound("elcentro", coarse_blocks=[1], lbfgs_memory=1, **FEW)
    assert a.schedule.settings["lbfgs_memory"] == 30
    assert b.schedule.settings["lbfgs_memory"] == 1
    # Other directions after the second iteration: another schedule.
    assert not np.array_equal(a.schedule.commanded, b.schedule.commanded)


def test_sweep_bound_jobs_take_the_solver_settings():
    df = mre.sweep(records=["elcentro"], duration=1.0, variants={
        "fine": {"bound": {"coarse_blocks": [1], "max_iter": 4, "max_time_s": 600.0}},
        "mem1": {"bound": {"coarse_blocks": [1], "lbfgs_memory": 1, "max_iter": 4,
                           "max_time_s": 600.0}},
    })
    assert list(df["configuration"]) == ["fine", "mem1"]
    j2 = next(c for c in df.columns if str(c).startswith("J2_"))
    got = dict(zip(df["configuration"], df[j2]))
    for label, kw in (("fine", {}), ("mem1", {"lbfgs_memory": 1})):
        alone = mre.bound("elcentro", coarse_blocks=[1], **kw, **FEW)
        assert got[label] == _j2(alone), label
    # The two settings give two schedules, so the table's J2 tells them apart.
    assert got["fine"] != got["mem1"]


def test_every_start_keeps_its_convergence():
    r = mre.bound("elcentro", starts=["best-constant", "sliding-mode"], **FEW)
    conv = r.schedule.convergence
    assert [c["start"] for c in conv] == ["best-constant", "sliding-mode"]
    for c, st in zip(conv, r.schedule.starts):
        assert len(c["iteration"]) == len(c["objective"]) == len(c["pg_norm"]) > 0
        assert np.all(np.diff(c["iteration"]) > 0)
        # The history holds the gradient evaluations: never more than the evaluations.
        assert len(c["iteration"]) <= st["simulations"]


def test_the_schedule_has_a_notebook_view(j2_bound):
    from test_notebook_views import parse

    s = j2_bound.schedule
    text = repr(s)
    assert len(text.splitlines()) == 1 and len(text) < 300, text
    assert "clairvoyant-j2" in text and repr(s.best_start) in text
    page = parse(s._repr_html_())
    # The starts' table, and two figures: the schedule and every start's convergence.
    assert page.svgs == 2
    assert f"{s.best_start} (kept)" in page.cells
    kept = s.starts[0]
    assert f"{s.ratio('j2', kept['j2']):.3g}" in page.cells
    assert page.marks >= 2 + 2
