"""pzt.simulate against `pzt simulate` and against the loop's steady state."""

import numpy as np
import pytest

import pzt
from conftest import P885, read_json, run_program


def test_same_indices_and_trace_as_the_program(tmp_path):
    summary, trace = tmp_path / "run.json", tmp_path / "trace.csv"
    run_program("simulate", "--plant", P885 / "fit.json", "--kp", 20, "--ki", 40, "--kd", 0.001,
                "--t-end", 0.2, "--sample-interval", 1e-4, "--json", summary, "--out", trace)
    expected = read_json(summary)
    run = pzt.simulate(plant=P885 / "fit.json", kp=20, ki=40, kd=0.001, t_end=0.2,
                       sample_interval=1e-4)
    assert run["ok"]
    assert run["indices"] == expected["indices"]
    # The CSV holds the trace with 10 significant digits.
    table = np.genfromtxt(trace, delimiter=",", names=True)
    for column in table.dtype.names:
        assert run[column].shape == table[column].shape
        assert np.allclose(run[column], table[column], rtol=1e-9, atol=1e-18), column


def test_integral_action_reaches_the_reference():
    # The thesis stage; e [V] is the reference less x/d: the integrator drives it to zero, and
    # the error of the longer run is the smaller.
    short = pzt.simulate(kp=20, ki=60, t_end=1.0, sample_interval=1e-3)
    run = pzt.simulate(kp=20, ki=60, t_end=4.0, sample_interval=1e-3)
    assert abs(run["e_V"][-1]) < 1e-3 < abs(short["e_V"][-1])
    assert run["t_s"].base is not None  # the run's own vector, moved into numpy, not copied


def test_gains_object_drives_the_loop_it_was_tuned_on():
    gains = pzt.tune(plant=P885 / "fit.json", tuner="pso", index="IAE", budget=30, seed=1)
    run = pzt.simulate(plant=P885 / "fit.json", gains=gains)
    # The tuner integrates without an output grid: the same IAE to the integrator's tolerance.
    assert run["indices"]["IAE"] == pytest.approx(gains.cost, rel=1e-4)
