"""docs/python.md's worked example (without the plots) against the program's three commands."""

import pytest

import pzt
from conftest import P885, read_json, run_program

READ = dict(input_col="1", output_col="5", output_unit="um", rate=200)


@pytest.mark.filterwarnings("ignore:the discrete derivative needs a filter")
def test_fit_tune_export_as_the_program(tmp_path):
    fit = pzt.identify(P885 / "Model_Vi_Do.dat", validate=P885 / "Test_Vi_Do_Di.cols1-5.dat", **READ)
    best = []
    gains = pzt.tune(plant=fit, tuner="pso", index="IAE", budget=400, seed=1, u_limit=(-30, 150),
                     progress=lambda n, budget, cost: best.append(cost))
    hal = pzt.export(gains, format="linuxcnc", ts=1e-3, unit="mm")

    fit_json, gains_json, hal_file = tmp_path / "fit.json", tmp_path / "gains.json", tmp_path / "pid.hal"
    run_program("identify", P885 / "Model_Vi_Do.dat", "--input-col", 1, "--output-col", 5,
                "--output-unit", "um", "--rate", 200, "--validate", P885 / "Test_Vi_Do_Di.cols1-5.dat",
                "--out", fit_json)
    run_program("tune", "--plant", fit_json, "--tuner", "pso", "--index", "IAE", "--budget", 400,
                "--seed", 1, "--u-limit", "-30:150", "--quiet", "--out", gains_json)
    run_program("export", "--gains", gains_json, "--format", "linuxcnc", "--ts", "1e-3", "--unit", "mm",
                "--out", hal_file)
    assert fit.parameters == read_json(fit_json)["parameters"]
    expected = read_json(gains_json)
    assert (gains.kp, gains.ki, gains.kd, gains.cost) == (
        expected["Kp"], expected["Ki"], expected["Kd"], expected["cost"])
    assert len(best) == 400 and best[-1] == gains.cost
    assert hal.replace("<pzt.Gains>", str(gains_json)) == hal_file.read_text()
    # The measured stack does not fit the model within its noise: the fit says so and withholds
    # its intervals rather than report confident wrong ones.
    assert fit.intervals is None and fit.warnings
