"""pzt.identify against `pzt identify` on shipped data: the same fit to the last digit."""

import math

import numpy as np
import pytest

import pzt
from conftest import GENERATED, read_json, run_program

LOG = GENERATED / "triangle.csv"
VALIDATION = GENERATED / "multisine.csv"


@pytest.fixture(scope="module")
def program_fit(tmp_path_factory):
    out = tmp_path_factory.mktemp("identify") / "fit.json"
    run_program("identify", LOG, "--validate", VALIDATION, "--out", out)
    return read_json(out)


@pytest.fixture(scope="module")
def module_fit():
    return pzt.identify(LOG, validate=VALIDATION)


def without_times(d):
    """fit.json less what differs between two runs: wall-clock times."""
    if isinstance(d, dict):
        return {k: without_times(v) for k, v in d.items() if k != "wall_time_s"}
    if isinstance(d, list):
        return [without_times(v) for v in d]
    return d


def differences(a, b, where=""):
    """The places where two fit.json trees differ, with the relative difference of numbers."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [(where, "keys", sorted(a.keys() ^ b.keys()))]
        return [d for k in a for d in differences(a[k], b[k], f"{where}/{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{where}/{i}")]
    if isinstance(a, float) and isinstance(b, (int, float)) and a != b:
        return [(where, "relative", abs(a - b) / max(abs(a), abs(b)))]
    return [] if a == b else [(where, a, b)]


def test_same_fit_json_as_the_program(program_fit, module_fit):
    # The fit itself to the last digit.
    assert module_fit.parameters == program_fit["parameters"]
    assert module_fit.to_dict()["logs"][0]["rmse_m"] == program_fit["logs"][0]["rmse_m"]
    # The covariance (std_error, ci95, correlation) to 1e-12: Ceres orders the parameter blocks
    # by their addresses, so its last digits depend on where the process's heap put them.
    for where, kind, value in differences(without_times(module_fit.to_dict()),
                                          without_times(program_fit)):
        assert kind == "relative" and value < 1e-12, (where, kind, value)
        assert where.split("/")[1] in ("std_error", "ci95", "ci95_simultaneous", "correlation",
                                       "conditional_uncertainty", "combinations", "profiled",
                                       "diagnostics"), where
    assert module_fit.intervals.keys() == program_fit["ci95"].keys()


def test_fit_recovers_the_generating_truth(module_fit):
    truth = read_json(GENERATED / "truth.json")["parameters"]
    for name in module_fit.free:
        if name in truth:
            lo, hi = module_fit.intervals[name]
            width = hi - lo
            # Within the 95 % interval widened twofold (one log of four; a fit, not an oracle).
            assert lo - width <= truth[name] <= hi + width, name


def test_arrays_give_the_same_fit_as_the_file(module_fit):
    table = np.loadtxt(LOG, delimiter=",", skiprows=1)
    fit = pzt.identify([(table[:, 0], table[:, 1], table[:, 2])], validate=VALIDATION)
    assert fit.parameters == module_fit.parameters


def test_predict_reproduces_the_fits_residual(module_fit):
    log = pzt.read_log(LOG)
    prediction = module_fit.predict(log.t_s, log.u, log=0)
    rmse = math.sqrt(np.mean((log.y - prediction) ** 2))
    assert rmse == pytest.approx(module_fit.logs[0]["rmse_m"], rel=1e-9)
    # From rest the prediction differs from the fit's by the offset and initial hysteresis only.
    free = module_fit.predict(log.t_s, log.u)
    assert free.shape == log.t_s.shape
    assert np.max(np.abs(free - prediction)) < 0.1 * np.ptp(log.y)


def test_options_are_the_programs_flags(tmp_path):
    out = tmp_path / "fit.json"
    run_program("identify", LOG, "--screening-starts", "0", "--fix", "gamma=0.03", "--out", out)
    fit = pzt.identify(LOG, screening_starts=0, fix={"gamma": 0.03})
    assert fit.parameters == read_json(out)["parameters"]
    assert fit.parameters["gamma"] == 0.03


def test_errors_are_value_errors_with_the_programs_message():
    with pytest.raises(ValueError) as caught:
        pzt.identify(LOG, loss="quadratic")
    done = run_program("identify", LOG, "--loss", "quadratic", check=False)
    assert done.returncode == 2
    assert str(caught.value) in done.stderr
    with pytest.raises(pzt.InputError):
        pzt.identify(GENERATED / "no-such-log.csv")


def test_validate_periodic_and_the_reports_data_are_the_programs(tmp_path):
    out = tmp_path / "fit.json"
    run_program("identify", LOG, "--validate", VALIDATION, "--validate-periodic", VALIDATION,
                "--out", out)
    expected = read_json(out)
    fit = pzt.identify(LOG, validate=VALIDATION, validate_periodic=VALIDATION)
    assert fit.parameters == expected["parameters"]
    assert without_times(fit.to_dict()["validation_periodic"]) == without_times(
        expected["validation_periodic"])
    assert expected["validation_periodic"][0]["samples"] > 0
    # What --report plots against the measured log: the prediction whose RMSE fit.json records.
    log = pzt.read_log(VALIDATION)
    (prediction,) = fit.validation_predictions
    rmse = math.sqrt(np.mean((log.y - prediction) ** 2))
    assert rmse == pytest.approx(expected["validation"][0]["rmse_m"], rel=1e-9)


def test_max_memory_refuses_the_fit_as_the_program_does(tmp_path):
    done = run_program("identify", LOG, "--max-memory", "1M", "--out", tmp_path / "fit.json",
                       check=False)
    assert done.returncode == 2 and not (tmp_path / "fit.json").exists()
    with pytest.raises(ValueError) as caught:
        pzt.identify(LOG, max_memory="1M")
    assert str(caught.value).replace("max_memory", "--max-memory") in done.stderr
    assert pzt.identify(LOG, max_memory="1G").parameters == pzt.identify(LOG).parameters
