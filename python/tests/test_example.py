"""docs/python.md's worked example, run as the page gives it (its plots on matplotlib's Agg
backend), against the program's three commands."""

import os
import re

import pytest

from conftest import P885, SOURCE, read_json, run_program


PAGE = SOURCE / "docs" / "python.md"


def example_code():
    text = PAGE.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "docs/python.md should have one python block, the worked example"
    return blocks[0]


@pytest.mark.filterwarnings("ignore:the discrete derivative needs a filter")
def test_the_worked_example_gives_the_programs_answers(tmp_path, monkeypatch):
    import matplotlib  # python3-matplotlib (scripts/quickstart.sh)
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    os.symlink(SOURCE / "datasets", tmp_path / "datasets")  # the example's relative paths
    scope = {}
    exec(compile(example_code(), str(PAGE), "exec"), scope)
    fit, gains, best = scope["fit"], scope["gains"], scope["best"]
    assert (tmp_path / "fit_and_step.png").stat().st_size > 10000

    fit_json, gains_json, hal_file = tmp_path / "fit.json", tmp_path / "gains.json", tmp_path / "p.hal"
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
    hal = (tmp_path / "pid.hal").read_text()
    assert hal.replace("<pzt.Gains>", str(gains_json)) == hal_file.read_text()
    # The measured stack does not fit the model within its noise: the fit says so and withholds
    # its intervals rather than report confident wrong ones.
    assert fit.intervals is None and fit.warnings
