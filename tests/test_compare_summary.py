"""summary.md tables from a hand-made tidy table: ranking, ratios to the paper's fusion, marks."""

import pandas as pd

from limbtrack.evaluation.metrics import nees_bounds
from limbtrack.evaluation.summary import aggregate, group_problems, overall_table, paper_figures_table, ratio_matrix, scenario_table


def _table():
    rows = []
    for seed, (conf, kal, gated) in enumerate([(10.0, 20.0, 4.0), (14.0, 30.0, 6.0)]):
        rows += [("s1", seed, "confidence", "rmse_mm", conf), ("s1", seed, "kalman", "rmse_mm", kal),
                 ("s1", seed, "gated-kalman", "rmse_mm", gated), ("s2", seed, "confidence", "rmse_mm", 100.0),
                 ("s2", seed, "kalman", "rmse_mm", 50.0), ("s1", seed, "gated-kalman", "nees_mean", 1.0),
                 ("s1", seed, "kalman", "nees_mean", 40.0),
                 ("x-move-bmi160", seed, "imu-paper", "final_error_mm", 7.0 + 2 * seed)]
    return pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"])


def test_scenario_table_ranks_by_mean_rmse_and_marks_the_paper_method():
    t = scenario_table(aggregate(_table()), "s1")
    assert list(t.estimator) == ["gated-kalman", "**confidence** (paper)", "kalman"]
    assert list(t["RMSE mm"]) == ["5.0 ± 1.4", "12.0 ± 2.8", "25.0 ± 7.1"]
    assert list(t["× paper"]) == [f"{5 / 12:.2f}", "1.00", f"{25 / 12:.2f}"]
    lo, hi = nees_bounds(2)
    assert lo < 1.0 < hi < 40.0
    assert t.loc[t.estimator == "gated-kalman", "NEES/3"].item() == "1.00 ✓"
    assert t.loc[t.estimator == "kalman", "NEES/3"].item() == "40.00 ✗"


def test_ratio_matrix_and_overall_standing():
    agg = aggregate(_table())
    m = ratio_matrix(agg).set_index("scenario")
    assert m.loc["s1", "kalman"] == "25.0 (2.08)"
    assert m.loc["s2", "kalman"] == "50.0 (0.50)"
    assert m.loc["s1", "**confidence** (paper)"] == "12.0"
    overall = overall_table(agg).set_index("estimator")
    assert overall.loc["kalman", "beats paper fusion"] == "1/2"  # worse on s1, better on s2
    assert overall.loc["gated-kalman", "beats paper fusion"] == "1/1"


def test_paper_figures_sit_beside_this_runs_values():
    t = paper_figures_table(_table(), zero_reduction=0.57)
    imu = t.iloc[0]
    assert imu["paper"] == "7.8" and imu["ours, paper's method"] == "imu-paper: 8.0 ± 1.4"
    assert t.iloc[1]["ours, paper's method"].startswith("57 %")


def test_problems_are_merged_over_seeds():
    merged = group_problems(["a seed 0 imu-paper: imu-paper: no rest", "a seed 2 imu-paper: imu-paper: no rest",
                             "b seed 1: case not built: short"])
    assert merged == ["a imu-paper (seeds 0, 2): no rest", "b seed 1: case not built: short"]


def test_overall_standing_is_in_numeric_rank_order_past_ten_estimators():
    """Mean ranks of 2 and 10 or more: 2.xx comes first (a text sort put "10.xx" before "2.xx")."""
    from limbtrack.evaluation.estimator_runs import HARNESS_ESTIMATORS

    names = list(HARNESS_ESTIMATORS)[:12]
    rows = [(s, 0, name, "rmse_mm", float(rank)) for s in ("s1", "s2") for rank, name in enumerate(names, start=1)]
    overall = overall_table(aggregate(pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"])))
    ranks = [float(r) for r in overall["mean rank"]]
    assert ranks == sorted(ranks) and ranks[:3] == [1.0, 2.0, 3.0] and ranks[-1] == 12.0
