"""Imitation: walker B recognises a walk and walks it itself from its own start pose."""

from __future__ import annotations

from typing import Dict, Literal, Tuple

import numpy as np
import pytest

import srnpb


def test_trained_walks_are_imitated_from_another_pose(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    # Measured with this model of one recording per walk: line 3.7 mm, circle 7.3 mm.
    for name, bound in (("line", 0.02), ("circle", 0.02)):
        done = srnpb.imitate(model, walks[name], seed=5, sway=0.015)
        assert done.label == name, done
        assert done.mean_dist < bound, done
        assert 0.9 < done.length_ratio < 1.1, done
        assert done.plan.shape[1] == 2 and done.walked.shape[1] == 2
        # B starts 1 m from A's start, turned 90 degrees.
        assert abs(np.linalg.norm(done.plan[0] - walks[name][0]) - 1.0) < 1e-9
        assert done.recognition.pb.shape == (len(walks[name]), len(done.pb))
        assert len(done.start) == 3
    done = srnpb.imitate(model, walks["line"], start=(-3.0, 2.0, -2.5))
    assert done.start == (-3.0, 2.0, -2.5)
    assert np.allclose(done.plan[0], (-3.0, 2.0))
    assert done.mean_dist < 0.1, done


def test_bad_input_is_refused(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    with pytest.raises(srnpb.DataError, match="at least 3"):
        srnpb.imitate(tiny, [[0.0, 0.0], [0.01, 0.0]])
    with pytest.raises(srnpb.DataError, match="never gets 0.08 m"):
        srnpb.imitate(tiny, np.zeros((40, 2)))
    with pytest.raises(srnpb.DataError, match="start"):
        srnpb.imitate(tiny, walks["line"], start=(0.0, 1.0))
    with pytest.raises(srnpb.SrnpbError, match="not finite"):
        srnpb.imitate(tiny, walks["line"], start=(float("nan"), 0.0, 0.0))
    with pytest.raises(srnpb.ParameterError, match="sway"):
        srnpb.imitate(tiny, walks["line"], sway=-1.0)


def test_course_fitted_to_an_untrained_walk(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    seen = walks["line2"]
    fit = model.fit_course(seen)
    assert fit.pbs.shape == (model.config["course_networks"], model.config["pb"])
    # The fitted course beats the best trained label's (measured RMS: 21 mm against 114 mm).
    assert fit.rmse < 0.5 * fit.label_rmse, fit
    course = model.generate(fit.pbs, len(seen) - 30, start=seen[:30])
    assert np.sqrt(np.mean(np.sum((course - seen[30:]) ** 2, axis=1))) == pytest.approx(fit.rmse, rel=1e-12)
    with pytest.raises(ValueError, match="primer"):
        model.fit_course(seen, primer=0)
    with pytest.raises(ValueError, match="one per course network"):
        model.generate(fit.pbs[:1], 5)
    with pytest.raises(ValueError, match="values per PB vector"):
        model.generate(np.zeros((3, 5)), 5)
    with pytest.raises(ValueError, match="course PBs drive only generation"):
        model.predict(seen, fit.pbs)


def test_label_rule_reaches_imitation_and_forecast(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    seen = walks["line2"]
    rules: Tuple[Literal["nearest_pb", "window_error"], ...] = ("nearest_pb", "window_error")
    labels = {rule: model.recognise(seen, label_rule=rule).label for rule in rules}
    # The two rules end this walk on different labels (measured: circle and sine), so the
    # imitation's label shows which rule it read.
    assert labels["nearest_pb"] != labels["window_error"], labels
    for rule in rules:
        assert srnpb.imitate(model, seen, label_rule=rule).label == labels[rule]
    np.testing.assert_array_equal(
        model.forecast(seen[:100], label_rule="evidence"), model.forecast(seen[:100])
    )
    with pytest.raises(ValueError, match="label_rule.*nearest_pb"):
        model.forecast(seen[:100], label_rule="nearest")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="label_rule.*nearest_pb"):
        srnpb.imitate(model, seen, label_rule="window")  # type: ignore[arg-type]
