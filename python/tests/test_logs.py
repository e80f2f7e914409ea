"""pzt.read_log and pzt.Log against the file's own numbers and the program's messages."""

import numpy as np
import pytest

import pzt
from conftest import GENERATED, P885, run_program


def test_read_log_gives_the_files_numbers_in_si():
    path = GENERATED / "triangle.csv"
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    log = pzt.read_log(path)
    assert len(log) == table.shape[0]
    # numpy's parser and pzt's both round correctly: the same doubles.
    assert np.array_equal(log.t_s, table[:, 0])
    assert np.array_equal(log.u, table[:, 1])
    assert np.array_equal(log.y, table[:, 2])
    assert log.file == str(path)


def test_units_and_columns_as_the_programs_flags():
    # PI P-885.91: no time column (200 Hz), voltage in column 1, displacement column 5 [um].
    path = P885 / "Model_Vi_Do.dat"
    table = np.loadtxt(path)
    log = pzt.read_log(path, input_col="1", output_col="5", output_unit="um", rate=200)
    assert np.array_equal(log.t_s, np.arange(table.shape[0]) / 200.0)
    assert np.array_equal(log.u, table[:, 0])
    assert np.allclose(log.y, table[:, 4] * 1e-6, rtol=1e-15, atol=0)


def test_arrays_are_read_only_views_of_the_log():
    log = pzt.read_log(GENERATED / "triangle.csv")
    a, b = log.t_s, log.t_s
    assert np.shares_memory(a, b)  # a view of the log's vector, not a copy per access
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0] = 1.0


def test_log_from_arrays_is_checked_like_a_file():
    t = np.arange(100) * 1e-4
    log = pzt.Log(t, np.sin(t), np.cos(t), name="mine")
    assert len(log) == 100 and log.file == "mine"
    with pytest.raises(pzt.InputError, match="time does not increase"):
        pzt.Log(t[::-1], np.sin(t), np.cos(t))
    with pytest.raises(ValueError):
        pzt.Log(t, np.sin(t)[:50], np.cos(t))


def test_bad_file_is_an_input_error_with_the_programs_message(tmp_path):
    bad = tmp_path / "bad.csv"
    rows = ["t_s,voltage_V,displacement_m"] + [f"{i * 1e-4},{i},{i * 1e-8}" for i in range(30)]
    rows[7] = "6e-4,abc,1e-8"
    bad.write_text("\n".join(rows) + "\n")
    with pytest.raises(pzt.InputError) as caught:
        pzt.read_log(bad)
    assert isinstance(caught.value, ValueError)
    message = str(caught.value)
    assert message.startswith(f"{bad}:8")
    done = run_program("identify", bad, check=False)
    assert done.returncode == 2
    assert message in done.stderr


def test_unknown_option_is_refused():
    with pytest.raises(ValueError, match="unknown option 'rat'"):
        pzt.read_log(GENERATED / "triangle.csv", rat=200)
