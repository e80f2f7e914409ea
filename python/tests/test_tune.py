"""pzt.tune against `pzt tune`: the same gains, cost and history for the same seed."""

import pytest

import pzt
from conftest import P885, read_json, run_program

PLANT = P885 / "fit.json"
RUNS = [("pso", "IAE", 120, 3, []), ("ga", "ITSE", 100, 5, ["population=20"]),
        ("nlopt:LN_BOBYQA", "IAE", 60, 1, [])]


@pytest.mark.parametrize("tuner,index,budget,seed,params", RUNS)
def test_same_gains_as_the_program(tmp_path, tuner, index, budget, seed, params):
    out = tmp_path / "gains.json"
    run_program("tune", "--tuner", tuner, "--index", index, "--budget", budget, "--seed", seed,
                *[a for p in params for a in ("--param", p)],
                "--plant", PLANT, "--u-limit", "-30:150", "--quiet", "--out", out)
    expected = read_json(out)
    gains = pzt.tune(plant=PLANT, tuner=tuner, index=index, budget=budget, seed=seed,
                     params=params, u_limit=(-30, 150))
    assert (gains.kp, gains.ki, gains.kd) == (expected["Kp"], expected["Ki"], expected["Kd"])
    record = gains.to_dict()
    for key in ("Kp", "Ki", "Kd", "controller", "plant", "observer_model", "initial_state"):
        assert record[key] == expected[key], key
    for key in ("cost", "evaluations", "gradient_evaluations", "non_finite_evaluations",
                "native_code", "termination", "message", "history", "scenario", "index", "seed",
                "threads", "budget", "tuner", "tuner_parameters", "indices", "constraints",
                "step_metrics", "margins"):
        assert record[key] == expected[key], key


def test_patience_stops_where_the_program_stops(tmp_path):
    out = tmp_path / "gains.json"
    run_program("tune", "--tuner", "pso", "--index", "IAE", "--budget", 400, "--seed", 2,
                "--patience", 40, "--plant", PLANT, "--quiet", "--out", out)
    expected = read_json(out)
    gains = pzt.tune(plant=PLANT, tuner="pso", index="IAE", budget=400, seed=2, patience=40)
    record = gains.to_dict()
    assert expected["evaluations"] < 400 and expected["termination"] == "callback-stop"
    for key in ("Kp", "Ki", "Kd", "cost", "evaluations", "termination", "history"):
        assert record[key] == expected[key], key
    with pytest.raises(ValueError, match="patience"):
        pzt.tune(tuner="pso", index="IAE", budget=20, patience=-1)


def test_a_fit_object_is_a_plant():
    fit_json = read_json(PLANT)
    by_path = pzt.tune(plant=PLANT, tuner="pso", index="IAE", budget=40, seed=2)
    by_dict = pzt.tune(plant=fit_json["parameters"], tuner="pso", index="IAE", budget=40, seed=2)
    assert (by_path.kp, by_path.ki, by_path.kd) == (by_dict.kp, by_dict.ki, by_dict.kd)


def test_progress_sees_every_evaluation_and_can_stop_the_run():
    seen = []
    gains = pzt.tune(tuner="pso", index="IAE", budget=60, seed=1,
                     progress=lambda n, budget, best: seen.append((n, budget, best)))
    assert [n for n, _, _ in seen] == list(range(1, 61))
    assert seen[-1][2] == gains.cost
    assert all(b2 <= b1 for (_, _, b1), (_, _, b2) in zip(seen, seen[1:]))
    # Two threads: the callback runs on the tuner's threads, and the seed gives the same gains.
    seen_two = []
    two = pzt.tune(tuner="pso", index="IAE", budget=60, seed=1, threads=2,
                   progress=lambda n, budget, best: seen_two.append(n))
    assert (two.kp, two.ki, two.kd, two.cost) == (gains.kp, gains.ki, gains.kd, gains.cost)
    assert sorted(seen_two) == list(range(1, 61))
    stopped = pzt.tune(tuner="pso", index="IAE", budget=60, seed=1, progress=lambda n, budget, best: n < 10)
    record = stopped.to_dict()
    assert record["evaluations"] == 10 and record["termination"] == "callback-stop"


def test_an_exception_in_progress_reaches_the_caller():
    def fail(n, budget, best):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        pzt.tune(tuner="pso", index="IAE", budget=30, progress=fail)


def test_bad_arguments_raise_the_programs_message():
    with pytest.raises(ValueError) as caught:
        pzt.tune(tuner="no-such-tuner", index="IAE", budget=10)
    done = run_program("tune", "--tuner", "no-such-tuner", "--index", "IAE", "--budget", 10, "--out", "/nonexistent/g.json",
                       check=False)
    assert done.returncode == 2 and str(caught.value) in done.stderr


def test_robust_gives_the_programs_gains_and_check(tmp_path):
    out = tmp_path / "gains.json"
    run_program("tune", "--tuner", "pso", "--index", "IAE", "--budget", 30, "--seed", 4,
                "--robust", 3, "--robust-stat", "worst", "--robust-seed", 7, "--robust-check", 4,
                "--t-end", 0.1, "--plant", PLANT, "--u-limit", "-30:150", "--quiet", "--out", out)
    expected = read_json(out)
    with pytest.warns(UserWarning, match="conditional_uncertainty"):
        gains = pzt.tune(plant=PLANT, tuner="pso", index="IAE", budget=30, seed=4, robust=3,
                         robust_stat="worst", robust_seed=7, robust_check=4, t_end=0.1,
                         u_limit=(-30, 150))
    record = gains.to_dict()
    for key in ("Kp", "Ki", "Kd", "cost", "history", "robust", "margins", "constraints"):
        assert record[key] == expected[key], key
    assert record["robust"]["check"]["plants"] == 4
    with pytest.raises(ValueError, match="robust"):
        pzt.tune(tuner="pso", index="IAE", budget=20, robust=2)  # the thesis stage: no fit


@pytest.mark.parametrize("target,options,kwargs", [
    ("pzt", ["--sensor-noise", "5e-9", "--derivative-noise", "0.5"],
     dict(sensor_noise=5e-9, derivative_noise=0.5)),
    ("linuxcnc", ["--computation-delay", "--initial-state", "rest"],
     dict(computation_delay=True, initial_state="rest"))])
def test_target_tunes_the_programs_sampled_loop(tmp_path, target, options, kwargs):
    out = tmp_path / "gains.json"
    run_program("tune", "--tuner", "pso", "--index", "IAE", "--budget", 30, "--seed", 5,
                "--target", target, "--ts", "2e-4", "--t-end", 0.05, *options, "--plant", PLANT,
                "--u-limit", "-30:150", "--quiet", "--out", out)
    expected = read_json(out)
    gains = pzt.tune(plant=PLANT, tuner="pso", index="IAE", budget=30, seed=5, target=target,
                     ts=2e-4, t_end=0.05, u_limit=(-30, 150), **kwargs)
    record = gains.to_dict()
    for key in ("Kp", "Ki", "Kd", "cost", "history", "target", "target_run", "initial_state",
                "constraints"):
        assert record[key] == expected[key], key
    with pytest.raises(ValueError, match="need target"):
        pzt.tune(tuner="pso", index="IAE", budget=20, ts=1e-3)
