"""srnpb.sklearn: the estimators inside cross_val_score, GridSearchCV and a Pipeline, pickling,
cloning, and scikit-learn's own estimator checks that apply to lists of recordings."""

from __future__ import annotations

import inspect
import pickle
from typing import Any, Dict, List

import numpy as np
import pytest
from numpy.typing import NDArray

pytest.importorskip("sklearn")

from sklearn.base import clone  # type: ignore[import-untyped]  # noqa: E402
from sklearn.model_selection import GridSearchCV, cross_val_score  # type: ignore[import-untyped]  # noqa: E402
from sklearn.pipeline import make_pipeline  # type: ignore[import-untyped]  # noqa: E402
from sklearn.preprocessing import FunctionTransformer  # type: ignore[import-untyped]  # noqa: E402
from sklearn.utils import estimator_checks as checks  # type: ignore[import-untyped]  # noqa: E402

import srnpb  # noqa: E402
from srnpb.sklearn import PBClassifier, PBForecaster  # noqa: E402

from shapes import recordings  # noqa: E402

FAST: Dict[str, Any] = dict(epochs=150, hidden=8, seed=0)


def millimetres(xs: List[NDArray[np.float64]]) -> List[NDArray[np.float64]]:
    """A Pipeline step: recordings from metres to millimetres (the classifier is scale-free)."""
    return [1000.0 * x for x in xs]


def test_estimator_params_are_the_train_keywords() -> None:
    # The estimators spell srnpb.train's keywords out (scikit-learn reads them from __init__), so
    # this holds the three lists together. Times (t, time_unit) belong to the data, not the
    # estimator: X holds recordings without them.
    skip = {"data", "progress", "callback", "every", "t", "time_unit"}
    train = set(inspect.signature(srnpb.train).parameters) - skip
    assert set(PBClassifier().get_params()) == train
    assert set(PBForecaster().get_params()) == train | {"horizon"}


def test_classifier_labels_held_out_recordings() -> None:
    xs, ys = recordings(4, seed=0)
    test_x, test_y = recordings(2, seed=1)
    clf = PBClassifier(**FAST).fit(xs, ys)
    assert list(clf.classes_) == ["arc", "line", "zigzag"]
    proba = clf.predict_proba(test_x)
    assert proba.shape == (6, 3)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, rtol=1e-12)
    pred = clf.predict(test_x)
    assert list(pred) == list(clf.classes_[proba.argmax(axis=1)])
    assert 0 <= clf.score(test_x, test_y) <= 1


@pytest.mark.xfail(
    reason="classify's shape network keeps orientation and needs thousands of epochs: on these "
    "randomly turned shapes at 150 epochs it labels 2 of 6 (issue 11)",
    strict=True,
)
def test_classifier_labels_turned_shapes_after_a_short_training() -> None:
    xs, ys = recordings(4, seed=0)
    test_x, test_y = recordings(2, seed=1)
    assert PBClassifier(**FAST).fit(xs, ys).score(test_x, test_y) >= 5 / 6


def test_classifier_in_cross_val_score_grid_search_and_pipeline() -> None:
    xs, ys = recordings(3, seed=2)
    scores = cross_val_score(PBClassifier(**FAST), xs, ys, cv=3)
    assert scores.shape == (3,) and np.all((0 <= scores) & (scores <= 1))
    grid = GridSearchCV(PBClassifier(epochs=150, seed=0), {"hidden": [4, 8]}, cv=3).fit(xs, ys)
    assert grid.best_params_["hidden"] in (4, 8)
    assert len(grid.cv_results_["mean_test_score"]) == 2
    assert grid.best_estimator_.model_.config["hidden"] == grid.best_params_["hidden"]
    pipe = make_pipeline(FunctionTransformer(millimetres), PBClassifier(**FAST))
    pipe.fit(xs, ys)
    # The millimetre step changes nothing but rounding: the classifier is scale-free. (The
    # normalised points differ in their last bits, which 150 epochs of training amplify to about
    # 0.02 in a confidence, enough to flip a near-tie of this short training.)
    direct = PBClassifier(**FAST).fit(xs, ys)
    np.testing.assert_allclose(pipe.predict_proba(xs), direct.predict_proba(xs), atol=0.05)


def test_classifier_pickles_clones_and_keeps_params() -> None:
    xs, ys = recordings(2, seed=3)
    clf = PBClassifier(**FAST, window=12).fit(xs, ys)
    back = pickle.loads(pickle.dumps(clf))
    assert isinstance(back.model_, srnpb.Model)
    assert back.model_.to_json() == clf.model_.to_json()
    np.testing.assert_array_equal(back.predict_proba(xs), clf.predict_proba(xs))
    fresh = clone(clf)
    assert fresh.get_params() == clf.get_params() and not hasattr(fresh, "model_")
    assert fresh.set_params(hidden=5).hidden == 5
    assert clf.model_.config["window"] == 12
    # Fitting is deterministic and idempotent; predictions do not depend on the order of X.
    assert clone(clf).fit(xs, ys).model_.to_json() == clf.model_.to_json()
    assert clf.fit(xs, ys) is clf
    assert list(clf.predict(xs[::-1])) == list(clf.predict(xs))[::-1]


def test_classifier_refuses_bad_input() -> None:
    xs, ys = recordings(1)
    with pytest.raises(srnpb.DataError, match="2 classes"):
        PBClassifier(**FAST).fit(xs[:1], ys[:1])
    with pytest.raises(srnpb.DataError, match="one per recording"):
        PBClassifier(**FAST).fit(xs, ys[:2])
    with pytest.raises(srnpb.DataError, match="list of"):
        PBClassifier(**FAST).fit(np.zeros((10, 2)), ys)
    with pytest.raises(srnpb.ParameterError):
        PBClassifier(epochs=1, hidden=0).fit(xs, ys)
    broken = [x.copy() for x in xs]
    broken[1][3, 0] = np.nan
    with pytest.raises(srnpb.DataError, match="finite|NaN"):
        PBClassifier(**FAST).fit(broken, ys)
    from sklearn.exceptions import NotFittedError  # type: ignore[import-untyped]

    with pytest.raises(NotFittedError):
        PBClassifier().predict(xs)


def test_forecaster_beats_standing_still_and_scores_as_negative_ade() -> None:
    xs, _ = recordings(3, seed=4)
    est = PBForecaster(horizon=10, **FAST).fit(xs)
    (ahead,) = est.predict([xs[0][:30]], horizon=7)
    assert ahead.shape == (7, 2)
    score = est.score(xs)
    assert score < 0
    # Standing still at the last observed position, scored the same way.
    still = -np.mean([np.linalg.norm(x[-10:] - x[-11], axis=1).mean() for x in xs])
    assert score > still
    # By hand: the same number; labels given as y (as cross_val_score passes them) change nothing.
    ade = [np.linalg.norm(est.predict([x[:-10]])[0] - x[-10:], axis=1).mean() for x in xs]
    assert score == -float(np.mean(ade))
    assert est.score(xs, ["a"] * len(xs)) == score
    assert cross_val_score(PBForecaster(horizon=10, **FAST), xs, cv=3).shape == (3,)
    back = pickle.loads(pickle.dumps(est))
    np.testing.assert_array_equal(back.predict(xs[:2])[1], est.predict(xs[:2])[1])
    with pytest.raises(srnpb.DataError, match="horizon"):
        est.score([xs[0][:5]])


def test_grid_search_picks_the_forecaster_horizon_independent_setting() -> None:
    xs, _ = recordings(3, seed=5)
    grid = GridSearchCV(PBForecaster(horizon=10, epochs=150, seed=0), {"hidden": [4, 8]}, cv=3)
    grid.fit(xs)
    assert np.all(grid.cv_results_["mean_test_score"] < 0)


# scikit-learn's checks that build no (n_samples, n_features) data, and so apply to estimators of
# recordings. The other 37 fit on such matrices (see srnpb/sklearn.py's docstring); what they
# test (fit returns self, pickling, idempotent fit, order invariance, NaN refused) is tested
# above on recordings.
GENERIC = [
    "check_no_attributes_set_in_init",
    "check_parameters_default_constructible",
    "check_get_params_invariance",
    "check_set_params",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_estimator_repr",
    "check_estimator_cloneable",
    "check_estimator_tags_renamed",
    "check_valid_tag_types",
    "check_mixin_order",
    "check_estimators_unfitted",
    "check_non_transformer_estimators_n_iter",
]
CLASSIFIER = [
    "check_classifiers_one_label_sample_weights",
    "check_supervised_y_no_nan",
    "check_decision_proba_consistency",
]


@pytest.mark.parametrize(
    "estimator, name",
    [(PBClassifier(), n) for n in GENERIC + CLASSIFIER] + [(PBForecaster(), n) for n in GENERIC],
    ids=lambda v: v if isinstance(v, str) else type(v).__name__,
)
def test_sklearn_estimator_checks(estimator: Any, name: str) -> None:
    getattr(checks, name)(type(estimator).__name__, estimator)
