"""graspd.stats: the interval and the paired test behind examples/compare_runs.py."""

import math

import pytest

from graspd import stats


def test_wilson_interval_known_values():
    lo, hi = stats.wilson_interval(21, 40)  # 0.525: the textbook Wilson score interval
    assert lo == pytest.approx(0.37497, abs=1e-5) and hi == pytest.approx(0.67065, abs=1e-5)
    assert stats.wilson_interval(0, 10)[0] == 0.0 and stats.wilson_interval(10, 10)[1] == 1.0
    assert stats.wilson_interval(0, 0) == (0.0, 1.0)
    # wider for fewer grasps, always around the rate
    for k, n in [(3, 8), (30, 80), (300, 800)]:
        lo, hi = stats.wilson_interval(k, n)
        assert lo < k / n < hi
    assert stats.wilson_interval(3, 8)[1] - stats.wilson_interval(3, 8)[0] > \
        stats.wilson_interval(300, 800)[1] - stats.wilson_interval(300, 800)[0]
    with pytest.raises(ValueError):
        stats.wilson_interval(5, 4)


def test_mcnemar_exact_against_the_binomial_sum():
    assert stats.mcnemar_exact(10, 2) == pytest.approx(2 * (1 + 12 + 66) / 4096)
    assert stats.mcnemar_exact(2, 10) == stats.mcnemar_exact(10, 2)
    assert stats.mcnemar_exact(0, 0) == 1.0 and stats.mcnemar_exact(4, 4) == 1.0
    assert stats.mcnemar_exact(0, 6) == pytest.approx(2 / 64)
    assert stats.mcnemar_exact(0, 6) < 0.05 < stats.mcnemar_exact(1, 5)
    with pytest.raises(ValueError):
        stats.mcnemar_exact(-1, 2)


def test_paired_counts_only_common_keys():
    a = {("r500", "seed0"): True, ("r500", "seed1"): False, ("r520", "seed0"): True, ("only_a", "seed0"): True}
    b = {("r500", "seed0"): True, ("r500", "seed1"): True, ("r520", "seed0"): False, ("only_b", "seed0"): False}
    c = stats.paired(a, b)
    assert (c.n, c.holds_a, c.holds_b, c.gained, c.lost) == (3, 2, 2, 1, 1)
    assert c.p == 1.0
    assert c.interval_a == stats.wilson_interval(2, 3)
    assert math.isclose(stats.paired({}, {}).p, 1.0)


def test_compare_runs_pairs_hands_table_records(tmp_path, capsys):
    import importlib.util
    import json
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "compare_runs", Path(__file__).resolve().parents[1] / "examples" / "compare_runs.py")
    cr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cr)
    for run, holds in (("a", [True, False, False, True]), ("b", [True, True, True, False])):
        d = tmp_path / run / "so100"
        d.mkdir(parents=True)
        for obj, (h0, h1) in (("r500", holds[:2]), ("r520", holds[2:])):
            (d / f"{obj}.json").write_text(json.dumps([{"id": "seed0", "object": obj, "hold": h0},
                                                        {"id": "seed1", "object": obj, "hold": h1}]))
            (d / f"{obj}.grasps.json").write_text("{}")  # grasp files are skipped
    assert cr.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    row = capsys.readouterr().out.strip().splitlines()[-1]
    assert row.startswith("| so100 | 4 | 2 (50%)") and "| 2 | 1 | 1.00 |" in row
    assert cr.main([str(tmp_path / "a"), str(tmp_path / "b"), "--hands", "panda"]) == 1
