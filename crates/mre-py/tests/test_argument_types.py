"""Every keyword of the public functions refuses a value of the wrong type with a
``TypeError`` naming it (issue 21, class 13; the README promises ``dt must be a number, got
str 'fast'``): the keyword settings too (``dt``, ``current_a``, any controller key), not only
the named arguments. A wrong type is never an ``MreError``, an ``OverflowError`` or a panic."""

import pytest

import mre

S = "fast"  # a str where a number is wanted


def _cases():
    c = []

    def add(case_id, name, call):
        c.append(pytest.param(name, call, id=case_id))

    # simulate: named arguments and keyword settings ([sim] and the controller's table)
    add("simulate-record", "record", lambda d: mre.simulate(42, controller="passive"))
    add("simulate-controller", "controller", lambda d: mre.simulate(controller=42))
    add("simulate-scale", "scale", lambda d: mre.simulate(controller="passive", scale=S))
    add("simulate-duration", "duration", lambda d: mre.simulate(controller="passive", duration=S))
    add("simulate-config", "config", lambda d: mre.simulate(controller="passive", config=42))
    add("simulate-structure", "structure",
        lambda d: mre.simulate(controller="passive", structure=S))
    add("simulate-isolator", "isolator", lambda d: mre.simulate(controller="passive", isolator=S))
    for key in ("dt", "ts", "stop_stroke_m", "max_steps"):
        add(f"simulate-{key}", key,
            lambda d, key=key: mre.simulate(controller="passive", duration=0.05, **{key: S}))
    add("simulate-current_a", "current_a",
        lambda d: mre.simulate(controller="passive", duration=0.05, current_a="2"))
    add("simulate-current_a-list", "current_a",
        lambda d: mre.simulate(controller="passive", duration=0.05, current_a=[2.0]))
    add("simulate-mpc-band", "band",
        lambda d: mre.simulate(controller="mpc-nn", duration=0.05, band=3))
    add("simulate-external-record", "record",
        lambda d: mre.simulate(42, controller=_Zero()))
    add("simulate-external-dt", "dt",
        lambda d: mre.simulate(controller=_Zero(), duration=0.05, dt=S))
    # compare and main_comparison
    add("compare-record", "record", lambda d: mre.compare(42, controllers=["passive"]))
    add("compare-controllers", "controllers", lambda d: mre.compare(controllers=42))
    add("compare-controller-name", "controller", lambda d: mre.compare(controllers=[42]))
    add("compare-scale", "scale", lambda d: mre.compare(controllers=["passive"], scale=S))
    add("compare-duration", "duration",
        lambda d: mre.compare(controllers=["passive"], duration=S))
    add("compare-config", "config", lambda d: mre.compare(controllers=["passive"], config=42))
    add("compare-dt", "dt", lambda d: mre.compare(controllers=["passive"], duration=0.05, dt=S))
    add("compare-current_a", "current_a",
        lambda d: mre.compare(controllers=["passive"], duration=0.05, current_a="2"))
    add("compare-variant-setting", "current_a",
        lambda d: mre.compare(controllers={"p": {"controller": "passive", "current_a": "2"}},
                              duration=0.05))
    add("main_comparison-record", "record", lambda d: mre.main_comparison(42))
    add("main_comparison-scale", "scale", lambda d: mre.main_comparison(scale=S))
    add("main_comparison-duration", "duration", lambda d: mre.main_comparison(duration=S))
    add("main_comparison-config", "config", lambda d: mre.main_comparison(config=42))
    # sweep
    add("sweep-records", "records", lambda d: mre.sweep(records=42))
    add("sweep-levels", "levels", lambda d: mre.sweep(levels=[S]))
    add("sweep-levels-scalar", "levels", lambda d: mre.sweep(levels=0.1))
    add("sweep-controllers", "controllers", lambda d: mre.sweep(controllers=42))
    add("sweep-variants", "variants", lambda d: mre.sweep(variants=42))
    add("sweep-settings", "settings", lambda d: mre.sweep(settings=42))
    add("sweep-settings-dt", "dt", lambda d: mre.sweep(settings={"dt": S}, duration=0.05))
    add("sweep-samples", "samples", lambda d: mre.sweep(samples=S))
    add("sweep-duration", "duration", lambda d: mre.sweep(duration=S))
    add("sweep-progress", "progress", lambda d: mre.sweep(progress=S, duration=0.05))
    add("sweep-keep_traces", "keep_traces", lambda d: mre.sweep(keep_traces=S, duration=0.05))
    add("sweep-threads", "threads", lambda d: mre.sweep(threads=S, duration=0.05))
    add("sweep-batch_size", "batch_size", lambda d: mre.sweep(batch_size=S, duration=0.05))
    # records
    add("load_record-path", "path", lambda d: mre.load_record(42))
    add("el_centro-version", "version", lambda d: mre.el_centro(3))
    add("Record-accel", "accel", lambda d: mre.Record(S, dt=0.01))
    add("Record-dt", "dt", lambda d: mre.Record([0.0, 1.0], dt=S))
    add("Record-name", "name", lambda d: mre.Record([0.0, 1.0], dt=0.01, name=3))
    add("Record.scaled", "factor", lambda d: mre.el_centro().scaled(S))
    add("Record.scaled_to_pga", "pga_g", lambda d: mre.el_centro().scaled_to_pga(S))
    add("Record.truncated", "duration", lambda d: mre.el_centro().truncated(S))
    add("Record.spectrum-periods", "periods", lambda d: mre.el_centro().spectrum(periods=S))
    add("Record.spectrum-zeta", "zeta", lambda d: mre.el_centro().spectrum(zeta=S))
    add("Record.accel_at", "t", lambda d: mre.el_centro().accel_at(S))
    # model objects
    for key in ("k1", "k0", "sigma2", "sigma1", "sigma0", "alpha2", "alpha1", "alpha0",
                "i_max", "min_stiffness_ratio", "envelope_m"):
        add(f"Isolator-{key}", key, lambda d, key=key: mre.Isolator(**{key: S}))
    add("Isolator.force-current", "current", lambda d: mre.Isolator().force(0.0, 0.0, S))
    add("Isolator.tangent_stiffness", "current",
        lambda d: mre.Isolator().tangent_stiffness(0.0, S))
    add("Isolator.band", "v", lambda d: mre.Isolator().band(0.0, S))
    add("Isolator.inverse", "force", lambda d: mre.Isolator().inverse(0.0, 0.0, S))
    add("Isolator.safe_current", "x", lambda d: mre.Isolator().safe_current(S))
    add("Isolator.clamp_current", "current", lambda d: mre.Isolator().clamp_current(0.0, S))
    for key in ("masses", "stiffness", "damping"):
        add(f"Structure-{key}", key, lambda d, key=key: mre.Structure(**{key: S}))
    add("Structure.modal_frequencies", "base_stiffness",
        lambda d: mre.Structure().modal_frequencies(S))
    add("Structure.stiffness_matrix", "base", lambda d: mre.Structure().stiffness_matrix(3))
    add("Structure.damping_matrix", "base", lambda d: mre.Structure().damping_matrix(3))
    add("Controller-name", "name", lambda d: mre.Controller(42))
    add("Controller-config", "config", lambda d: mre.Controller("passive", config=42))
    add("Controller-setting", "current_a", lambda d: mre.Controller("passive", current_a="2"))
    add("Controller.step-state", "state", lambda d: mre.Controller("passive").step(S, 0.0))
    add("Controller.step-ground_accel", "ground_accel",
        lambda d: mre.Controller("passive").step([0.0] * 6, S))
    add("Controller.step-t", "t", lambda d: mre.Controller("passive").step([0.0] * 6, 0.0, t=S))
    add("Plant-config", "config", lambda d: mre.Plant(config=42))
    add("Plant-base", "base", lambda d: mre.Plant(base=3))
    add("Plant.step-state", "state", lambda d: mre.Plant().step(S, 0.001, [0.0] * 3))
    add("Plant.step-dt", "dt", lambda d: mre.Plant().step([0.0] * 6, S, [0.0] * 3))
    add("Plant.step-ground_accel", "ground_accel",
        lambda d: mre.Plant().step([0.0] * 6, 0.001, S))
    add("Plant.step-current", "current",
        lambda d: mre.Plant().step([0.0] * 6, 0.001, [0.0] * 3, current=S))
    add("Plant.absolute_accel", "ground_accel",
        lambda d: mre.Plant().absolute_accel([0.0] * 6, S))
    add("Plant.isolator_force", "current",
        lambda d: mre.Plant().isolator_force([0.0] * 6, current=S))
    # fitting
    add("campaign-directory", "directory", lambda d: mre.campaign(42))
    add("campaign-seed", "seed", lambda d: mre.campaign(d / "c", seed=S))
    add("campaign-isolator", "isolator", lambda d: mre.campaign(d / "c", isolator=S))
    add("campaign-noise", "noise", lambda d: mre.campaign(d / "c", noise=S))
    add("campaign-preset", "preset", lambda d: mre.campaign(d / "c", preset=3))
    add("identify-data", "data", lambda d: mre.identify(42))
    for key in ("method", "seed", "population", "generations", "estimate_velocity",
                "velocity_window"):
        bad = 3 if key == "method" else S
        add(f"identify-{key}", key,
            lambda d, key=key, bad=bad: mre.identify(d / "t.csv", **{key: bad}))
    add("identify-bounds", "bounds", lambda d: mre.identify(d / "t.csv", bounds=42))
    add("train_inverse-data", "data", lambda d: mre.train_inverse(42))
    add("train_inverse-inputs", "inputs", lambda d: mre.train_inverse(inputs=S, current=[1.0]))
    for key in ("seed", "max_epochs", "max_fail", "train_rows", "threads", "time_limit_s",
                "sample_period_s"):
        add(f"train_inverse-{key}", key,
            lambda d, key=key: mre.train_inverse(d / "i.csv", **{key: S}))
    # results
    add("load_result-directory", "directory", lambda d: mre.load_result(42))
    return c


class _Zero:
    def step(self, t, state, ground_accel):
        return 0.0


@pytest.mark.parametrize("name, call", _cases())
def test_a_wrong_type_is_a_type_error_naming_the_keyword(tmp_path, name, call):
    with pytest.raises(TypeError) as info:
        call(tmp_path)
    assert type(info.value).__name__ != "PanicException"
    assert name in str(info.value), f"the TypeError must name `{name}`: {info.value}"


def test_the_readme_examples_of_wrong_types():
    with pytest.raises(TypeError, match=r"dt must be a number, got str 'fast'"):
        mre.simulate(controller="passive", dt="fast")
    with pytest.raises(TypeError, match=r"current_a must be a number, got str '2'"):
        mre.simulate(controller="passive", current_a="2")
    with pytest.raises(TypeError, match=r"record must be"):
        mre.simulate(42, controller="passive")


def test_right_types_of_other_kinds_still_pass():
    # An int where a float is wanted, a numpy float, a float for an integer key.
    import numpy as np

    a = mre.simulate(controller="passive", duration=0.05, current_a=2)
    b = mre.simulate(controller="passive", duration=0.05, current_a=np.float64(2.0))
    assert np.array_equal(a.current, b.current)
