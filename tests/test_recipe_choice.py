"""benchmarks/recipe_choice.py: candidates compared on the held-out validation exact
match at every SNR, and nothing read from test records."""

import json

import pytest

from tests.conftest import load_benchmark


def _run(path, figures, scored_on="validation", n=100, check=True):
    rows = [{"split": "unit", "method": "cnn", "snr_db": snr, "exact_match": 0.99,
             "scored_on": scored_on, "n_test": n,
             "threshold_check": ({"exact_match": {"accuracy": em, "f1": em - 0.1},
                                  "best": "accuracy"} if check else None)}
            for snr, em in figures.items()]
    rows.append({"split": "unit", "method": "trees", "snr_db": 0.0, "scored_on": scored_on})
    path.write_text(json.dumps(rows))
    return str(path)


def test_the_candidate_of_the_best_mean_held_out_figure_is_chosen(tmp_path):
    choice = load_benchmark("recipe_choice")
    a = _run(tmp_path / "a.json", {float("inf"): 0.8, 0.0: 0.5, -10.0: 0.2})
    b = _run(tmp_path / "b.json", {float("inf"): 0.7, 0.0: 0.6, -10.0: 0.35})
    out = tmp_path / "out"
    assert choice.main([f"reference={a}", f"paired={b}", "--out", str(out)]) == 0
    result = json.loads((out / "recipe_choice.json").read_text())
    assert result["best"] == "paired"  # 0.55 against 0.5; the row's own 0.99 is not read
    assert result["candidates"]["reference"]["mean"] == pytest.approx(0.5)
    assert result["candidates"]["paired"]["by_snr"]["-10.0"] == 0.35
    text = (out / "recipe_choice.md").read_text()
    assert "| paired **(best)** | 0.700 | 0.600 | 0.350 | 0.550 |" in text
    assert (out / "recipe_choice.png").stat().st_size > 0
    assert choice.main([f"reference={a}", f"paired={b}", "--out", str(tmp_path / "f1"),
                        "--criterion", "f1"]) == 0


@pytest.mark.parametrize("make, message", [
    (lambda p: _run(p, {0.0: 0.5}, scored_on="test"), "scored on 'test' records"),
    (lambda p: _run(p, {0.0: 0.5}, check=False), "has no threshold_check"),
    (lambda p: _run(p, {0.0: 0.5, 10.0: 0.6}), "accepted candidates read alike"),
    (lambda p: _run(p, {0.0: 0.5}, n=7), "accepted candidates read alike"),
])
def test_test_records_missing_checks_and_unlike_candidates_are_refused(tmp_path, capsys,
                                                                       make, message):
    choice = load_benchmark("recipe_choice")
    first = _run(tmp_path / "a.json", {0.0: 0.5})
    other = make(tmp_path / "b.json")
    with pytest.raises(SystemExit):
        choice.main([f"a={first}", f"b={other}", "--out", str(tmp_path / "out")])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
