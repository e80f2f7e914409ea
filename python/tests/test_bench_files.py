"""`pzt bench`'s runs.csv and histories.csv read by Python's csv module as they are: one column
per gain, one row per history point, the same gains as the best_INDEX.gains.json it writes."""

import csv

from conftest import read_json, run_program


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_runs_and_histories_read_without_parsing(tmp_path):
    out = tmp_path / "bench"
    run_program("bench", "--tuners", "pso,nlopt:LN_BOBYQA", "--indices", "itae,iae", "--seeds", 2,
                "--budget", 20, "--t-end", 0.05, "--quiet", "--no-plots", "--out", out)
    runs = read_rows(out / "runs.csv")
    histories = read_rows(out / "histories.csv")
    assert len(runs) == 8
    assert list(runs[0])[:8] == ["tuner", "index", "seed", "run_seed", "best_cost", "Kp", "Ki", "Kd"]
    for index in ("ITAE", "IAE"):
        best = min((r for r in runs if r["index"] == index), key=lambda r: float(r["best_cost"]))
        gains = read_json(out / f"best_{index}.gains.json")
        assert [float(best[k]) for k in ("Kp", "Ki", "Kd")] == [gains[k] for k in ("Kp", "Ki", "Kd")]
        assert float(best["best_cost"]) == gains["cost"]
    # Every run's history: rising evaluations, falling best cost, ending at its best_cost.
    for run in runs:
        mine = [h for h in histories
                if (h["tuner"], h["index"], h["seed"]) == (run["tuner"], run["index"], run["seed"])]
        assert mine and all(h["run_seed"] == run["run_seed"] for h in mine)
        evaluations = [int(h["evaluation"]) for h in mine]
        best = [float(h["best_cost"]) for h in mine]
        assert evaluations == sorted(set(evaluations)) and evaluations[-1] <= int(run["evaluations"])
        assert best == sorted(best, reverse=True) and best[-1] == float(run["best_cost"])
