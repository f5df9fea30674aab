"""Training, saving, loading and predicting with both classifiers, and one experiment, on small simulated data
(slow: the datasets are simulated first)."""
import json

import pytest

import clothsense

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def hanging_data(tmp_path_factory):
    out = tmp_path_factory.mktemp("hanging")
    assert clothsense.simulate.dataset("hanging", str(out), seed=5, quick=True) > 0
    return str(out)


def test_hanging_classifier_round_trip(hanging_data, tmp_path):
    model = clothsense.classify.HangingClassifier.train(hanging_data)
    model.save(str(tmp_path / "h.model"))
    loaded = clothsense.classify.HangingClassifier.load(str(tmp_path / "h.model"))
    a, b = model.evaluate(hanging_data), loaded.evaluate(hanging_data)
    assert a == b  # the file keeps the whole model
    assert a["single_view"]["mean"] == pytest.approx(1.0)  # every view is its own nearest reference


def test_lying_classifier_round_trip(tmp_path):
    data = tmp_path / "lying"
    clothsense.simulate.dataset("lying", str(data), seed=5, quick=True)
    model = clothsense.classify.LyingClassifier.train(str(data))
    model.save(str(tmp_path / "l.json"))
    loaded = clothsense.classify.LyingClassifier.load(str(tmp_path / "l.json"))
    assert loaded.categories == model.categories and len(model.categories) >= 2


def test_experiment_run_returns_its_report(tmp_path):
    r = clothsense.experiment.run("unfolding", str(tmp_path), seed=1, quick=True)
    with open(tmp_path / "unfolding.json") as f:
        assert r == json.load(f)
    assert r["experiment"] == "unfolding" and r["quick"] is True
