"""pzt.export against `pzt export`: the same file text, byte for byte."""

import pytest

import pzt
from conftest import P885, read_json, run_program

# The gains have no continuous derivative filter: every export warns (tested below).
pytestmark = pytest.mark.filterwarnings("ignore:the discrete derivative needs a filter")


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "gains.json"
    run_program("tune", "--tuner", "pso", "--index", "IAE", "--budget", 60, "--seed", 4, "--plant", P885 / "fit.json",
                "--u-limit", "-30:150", "--quiet", "--out", out)
    return out


@pytest.mark.parametrize("format", pzt.export_formats())
def test_same_text_as_the_program(tmp_path, tuned, format):
    out = tmp_path / "controller"
    run_program("export", "--gains", tuned, "--format", format, "--ts", "2e-4", "--out", out)
    assert pzt.export(tuned, format=format, ts=2e-4) == out.read_text()
    # The same gains tuned by the module: the same file but for the tuning record it embeds.
    mine = pzt.tune(plant=P885 / "fit.json", tuner="pso", index="IAE", budget=60, seed=4, u_limit=(-30, 150))
    text = pzt.export(mine, format=format, ts=2e-4).replace("<pzt.Gains>", str(tuned))
    if "tuning" not in text and "wall_time_s" not in text:
        assert text == out.read_text()


def test_options_are_the_programs_flags(tmp_path, tuned):
    out = tmp_path / "pid.hal"
    run_program("export", "--gains", tuned, "--format", "linuxcnc", "--ts", "1e-3", "--unit", "mm",
                "--anti-windup", "none", "--out", out)
    assert pzt.export(tuned, format="linuxcnc", ts=1e-3, unit="mm", anti_windup="none") == out.read_text()


def test_a_gains_dict_exports_as_its_file(tuned):
    text = pzt.export(read_json(tuned), format="yaml").replace("<gains dict>", str(tuned))
    assert text == pzt.export(tuned, format="yaml")


def test_bad_format_raises_the_programs_message(tmp_path, tuned):
    with pytest.raises(ValueError) as caught:
        pzt.export(tuned, format="excel")
    done = run_program("export", "--gains", tuned, "--format", "excel", "--out", tmp_path / "x",
                       check=False)
    assert done.returncode == 2 and str(caught.value) in done.stderr


def test_warnings_are_the_programs(tmp_path, tuned):
    done = run_program("export", "--gains", tuned, "--format", "json", "--out", tmp_path / "c.json")
    with pytest.warns(UserWarning) as caught:
        pzt.export(tuned, format="json")
    assert [f"pzt: warning: {w.message}" for w in caught] == [
        line for line in done.stderr.splitlines() if line.startswith("pzt: warning:")]


@pytest.mark.parametrize("format,options", [("json", []), ("linuxcnc", ["--computation-delay"])])
def test_verify_gives_the_programs_record_and_file(tmp_path, tuned, format, options):
    out, record = tmp_path / "controller", tmp_path / "verification.json"
    run_program("export", "--gains", tuned, "--format", format, "--ts", "2e-4", "--t-end", 0.2,
                *options, "--verify", "--verification", record, "--out", out)
    kwargs = dict(format=format, ts=2e-4, t_end=0.2, computation_delay=bool(options))
    assert pzt.verify(tuned, **kwargs) == read_json(record)
    assert pzt.export(tuned, verify=True, **kwargs) == out.read_text()


def test_an_unusable_verified_file_raises_as_the_program_exits_3(tmp_path, tuned):
    out = tmp_path / "c.json"
    done = run_program("export", "--gains", tuned, "--format", "json", "--ts", "2e-4", "--t-end", 0.2,
                       "--verify", "--max-degradation", 0, "--out", out, check=False)
    assert done.returncode == 3
    with pytest.raises(pzt.UnusableResult, match="degrades by") as raised:
        pzt.export(tuned, format="json", ts=2e-4, t_end=0.2, verify=True, max_degradation=0)
    assert str(raised.value) in done.stderr
