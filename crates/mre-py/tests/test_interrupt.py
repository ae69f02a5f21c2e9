"""Ctrl-C stops long calls (issue 16 §5): SIGINT from a timer thread during the call must
raise KeyboardInterrupt within 0.5 s (the Rust side looks at Python's signals every 50 ms).

compare and sweep also stop their work after the run in progress; a single run, a training
or an identification cannot be stopped midway and finishes on its own thread (its result is
dropped), so those calls here are kept short."""

import signal
import threading
import time

import pytest

import mre

DELAY_S = 0.3


@pytest.fixture(autouse=True)
def default_sigint_handler():
    """Each test installs the SIGINT handler it needs (issue 21, class 14): a parent that
    ignores SIGINT (a shell's background job, `nohup`) passes SIG_IGN on, and Python then
    installs no KeyboardInterrupt handler at start-up."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def _interrupted_within(call, limit_s=0.5):
    """Runs `call`, sends SIGINT to the main thread after DELAY_S, returns the seconds from
    the signal to the KeyboardInterrupt."""
    main = threading.main_thread().ident
    sent = []

    def fire():
        sent.append(time.monotonic())
        signal.pthread_kill(main, signal.SIGINT)

    timer = threading.Timer(DELAY_S, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        raised = time.monotonic()
    finally:
        timer.cancel()
    assert sent, "the call ended before the signal: make it longer"
    lag = raised - sent[0]
    assert lag < limit_s, f"KeyboardInterrupt {lag:.3f} s after SIGINT"
    return lag


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("campaign")
    mre.campaign(d, seed=1)
    return d


def test_compare_stops_on_ctrl_c():
    # 10x finer plant step: several seconds of work.
    _interrupted_within(lambda: mre.compare(dt=1e-4))
    # The extension still works afterwards.
    assert mre.simulate(controller="passive", duration=0.2).n_steps == 201


def test_sweep_stops_on_ctrl_c_serial_and_threaded():
    long = dict(records=["elcentro", "corralitos-000", "sylmar-090"], levels=[0.1, 0.2, 0.3],
                controllers=["fixed-base", "passive", "mpc-nn"], settings={"dt": 2e-4})
    _interrupted_within(lambda: mre.sweep(**long, threads=1))
    _interrupted_within(lambda: mre.sweep(**long, threads=2))


def test_identify_stops_on_ctrl_c(campaign_dir):
    _interrupted_within(lambda: mre.identify(campaign_dir / "tests.csv", method="hga",
                                             generations=200_000))


def test_train_inverse_stops_on_ctrl_c(campaign_dir):
    _interrupted_within(lambda: mre.train_inverse(campaign_dir / "inverse.csv", max_epochs=4))


def test_simulate_stops_on_ctrl_c():
    _interrupted_within(lambda: mre.simulate(controller="mpc-nn", dt=2e-5, max_steps=10**7))


def test_a_python_controller_stops_on_ctrl_c_at_once():
    # Issue 21, class 13: the KeyboardInterrupt raised inside (or between) the controller's
    # calls stops the run there, instead of after the rest of the record at 0 A.
    calls = []

    class Counting:
        def step(self, t, state, ground_accel):
            calls.append(t)
            return 0.0

    # 0.1 ms control period over the whole record: about 530,000 Python calls.
    _interrupted_within(lambda: mre.simulate(controller=Counting(), dt=1e-4, ts=1e-4))
    n = len(calls)
    time.sleep(0.2)
    assert len(calls) == n, "the controller was called after the KeyboardInterrupt"
    assert calls[-1] < 50.0, calls[-1]


def test_main_comparison_releases_the_gil():
    # Issue 21, class 13: another Python thread keeps running while the main job computes
    # (the highest safe constant current is searched off the GIL too; it held it ~2.2 s).
    stamps = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            stamps.append(time.monotonic())
            time.sleep(0.005)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.monotonic()
    try:
        cmp = mre.main_comparison(duration=10.0)
    finally:
        t1 = time.monotonic()
        stop.set()
        th.join()
    assert len(cmp) > 5
    inside = [t0] + [s for s in stamps if t0 <= s <= t1] + [t1]
    gap = max(b - a for a, b in zip(inside, inside[1:]))
    assert gap < 1.0, f"the other thread stood still {gap:.2f} s of a {t1 - t0:.2f} s call"
