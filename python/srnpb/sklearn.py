"""scikit-learn estimators: whole-recording classification and forecasting (``pip install srnpb[sklearn]``).

``X`` is a list of recordings, each an array-like of shape (T, dim) (T may differ between them),
so the estimators work in ``cross_val_score``, ``GridSearchCV`` and a ``Pipeline`` but not on the
(n_samples, n_features) matrices scikit-learn's generic checks feed::

    from sklearn.model_selection import cross_val_score
    from srnpb.sklearn import PBClassifier
    scores = cross_val_score(PBClassifier(epochs=300), recordings, labels, cv=3)

Every constructor keyword is a keyword of ``srnpb.train`` (None keeps the config's value).

scikit-learn's estimator checks (``sklearn.utils.estimator_checks``) that build no data pass
(``python/tests/test_sklearn.py`` runs all 15 for ``PBClassifier``, 12 for ``PBForecaster``:
parameters, cloning, ``repr``, ``set_params``, tags, unfitted errors). The other 37 do not apply:
they fit on generated (n_samples, n_features) matrices (dense, sparse, complex, memmapped), where
a row is one number per feature rather than a recording of T positions, and most expect
scikit-learn's own wording of its errors. What they check (fit returns self, pickling, a
deterministic fit, predictions independent of the order of X, NaN refused) is tested on
recordings instead. ``check_estimator`` itself runs only the cloning check, as the estimators'
tags declare no 2-D input.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, ClassifierMixin  # type: ignore[import-untyped]
from sklearn.utils.validation import check_is_fitted  # type: ignore[import-untyped]

from ._srnpb import DataError, Model, train

__all__ = ["PBClassifier", "PBForecaster"]


def _recordings(X: Any, what: str = "X") -> List[NDArray[np.float64]]:
    """``X`` as a list of (T, dim) float arrays; a 3-D array is n recordings of equal length."""
    if isinstance(X, np.ndarray) and X.ndim == 3:
        items: Sequence[Any] = list(X)
    elif isinstance(X, (list, tuple)):
        items = X
    else:
        raise DataError(
            f"{what}: expected a list of (T, dim) arrays (one per recording) or an (n, T, dim) "
            f"array, got {type(X).__name__}"
            + (f" of shape {X.shape}" if isinstance(X, np.ndarray) else "")
        )
    if not items:
        raise DataError(f"{what}: no recordings")
    out = []
    for i, x in enumerate(items):
        arr = np.asarray(x, dtype=np.float64)
        if arr.ndim != 2:
            raise DataError(f"{what}[{i}]: expected shape (T, dim), got shape {arr.shape}")
        out.append(arr)
    return out


class _PBEstimator(BaseEstimator):  # type: ignore[misc]
    """The keywords of ``srnpb.train``, shared by both estimators."""

    def __init__(
        self,
        *,
        config: Union[str, Mapping[str, Any], None] = None,
        hidden: Optional[int] = None,
        pb: Optional[int] = None,
        encoding: Optional[str] = None,
        optimizer: Union[str, Mapping[str, Any], None] = None,
        epochs: Optional[int] = None,
        eta_bp: Optional[float] = None,
        eta_pb: Optional[float] = None,
        loss_target: Optional[float] = None,
        closed_loop: Optional[float] = None,
        window: Optional[int] = None,
        eta_r: Optional[float] = None,
        train_noise: Optional[float] = None,
        seed: int = 0,
        unit: Optional[str] = None,
    ) -> None:
        self.config = config
        self.hidden = hidden
        self.pb = pb
        self.encoding = encoding
        self.optimizer = optimizer
        self.epochs = epochs
        self.eta_bp = eta_bp
        self.eta_pb = eta_pb
        self.loss_target = loss_target
        self.closed_loop = closed_loop
        self.window = window
        self.eta_r = eta_r
        self.train_noise = train_noise
        self.seed = seed
        self.unit = unit

    def _train(self, data: Dict[str, List[NDArray[np.float64]]]) -> Model:
        keys = _PBEstimator._get_param_names()
        return train(data, **{k: getattr(self, k) for k in keys})

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        # Lists of variable-length recordings, not (n_samples, n_features) matrices.
        tags.input_tags.two_d_array = False
        tags.input_tags.three_d_array = True
        return tags

    # Pickles the fitted network as its JSON model file, so a pickle needs no extension state.
    def __getstate__(self) -> Dict[str, Any]:
        state: Dict[str, Any] = dict(super().__getstate__())
        if isinstance(state.get("model_"), Model):
            state["model_"] = state["model_"].to_json()
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        state = dict(state)
        if isinstance(state.get("model_"), str):
            state["model_"] = Model.from_json(state["model_"])
        super().__setstate__(state)


def _classify(model: Model, xy: NDArray[np.float64]) -> Tuple[str, Dict[str, float]]:
    """A recording's label and {label: confidence} by the model's whole-recording classifier."""
    result = model.classify(xy)
    return str(result.label), {str(k): float(v) for k, v in result.confidence.items()}


class PBClassifier(ClassifierMixin, _PBEstimator):  # type: ignore[misc]
    """Which pattern a whole recording is: one PB per class, trained on the class's recordings.

    ``fit(X, y)``: ``X`` a list of (T, dim) recordings, ``y`` one label per recording (any values
    whose ``str`` differ). ``classes_`` are the sorted labels; ``predict_proba`` columns follow it.
    ``model_`` is the trained ``srnpb.Model``.
    """

    def fit(self, X: Any, y: ArrayLike) -> "PBClassifier":
        """Train one network on all recordings, each class's recordings sharing its PB."""
        xs = _recordings(X)
        labels = np.asarray(y)
        if labels.ndim != 1 or len(labels) != len(xs):
            raise DataError(f"y: expected {len(xs)} labels (one per recording), got shape {labels.shape}")
        classes = np.unique(labels)
        if len(classes) < 2:
            raise DataError(f"y: a classifier needs at least 2 classes, got {len(classes)}")
        names = [str(c) for c in classes]
        if len(set(names)) != len(names):
            raise DataError(f"y: classes {list(classes)} do not have distinct str() names")
        data = {n: [x for x, lab in zip(xs, labels) if lab == c] for n, c in zip(names, classes)}
        self.model_ = self._train(data)
        self.classes_ = classes
        return self

    def _decide(self, X: Any) -> List[Tuple[str, Dict[str, float]]]:
        check_is_fitted(self, "model_")
        return [_classify(self.model_, x) for x in _recordings(X)]

    def predict_proba(self, X: Any) -> NDArray[np.float64]:
        """Confidence per class, shape (n_recordings, n_classes), rows summing to 1."""
        decisions = self._decide(X)
        names = [str(c) for c in self.classes_]
        return np.array([[conf[n] for n in names] for _, conf in decisions])

    def predict(self, X: Any) -> NDArray[Any]:
        """The class of each recording, shape (n_recordings,)."""
        decisions = self._decide(X)
        index = {str(c): i for i, c in enumerate(self.classes_)}
        return np.asarray(self.classes_[[index[label] for label, _ in decisions]])


class PBForecaster(_PBEstimator):
    """Where a recording goes next: ``predict(prefixes, horizon)`` continues each prefix.

    ``fit(X, y=None)``: ``X`` a list of (T, dim) recordings; with ``y`` (one label per recording)
    recordings of a label share its PB, without it every recording gets its own. ``predict``
    recognises each prefix online, then runs the network in closed loop for ``horizon`` steps.
    ``score(X)`` is minus the average displacement error (ADE, mean Euclidean distance in the
    data's units) of forecasting the last ``horizon`` rows of each recording from the rest, so
    higher is better, as scikit-learn's model selection expects.
    """

    def __init__(
        self,
        *,
        horizon: int = 30,
        config: Union[str, Mapping[str, Any], None] = None,
        hidden: Optional[int] = None,
        pb: Optional[int] = None,
        encoding: Optional[str] = None,
        optimizer: Union[str, Mapping[str, Any], None] = None,
        epochs: Optional[int] = None,
        eta_bp: Optional[float] = None,
        eta_pb: Optional[float] = None,
        loss_target: Optional[float] = None,
        closed_loop: Optional[float] = None,
        window: Optional[int] = None,
        eta_r: Optional[float] = None,
        train_noise: Optional[float] = None,
        seed: int = 0,
        unit: Optional[str] = None,
    ) -> None:
        self.horizon = horizon
        super().__init__(
            config=config,
            hidden=hidden,
            pb=pb,
            encoding=encoding,
            optimizer=optimizer,
            epochs=epochs,
            eta_bp=eta_bp,
            eta_pb=eta_pb,
            loss_target=loss_target,
            closed_loop=closed_loop,
            window=window,
            eta_r=eta_r,
            train_noise=train_noise,
            seed=seed,
            unit=unit,
        )

    def fit(self, X: Any, y: Optional[ArrayLike] = None) -> "PBForecaster":
        """Train on the recordings (labelled by ``y`` if given)."""
        xs = _recordings(X)
        if y is None:
            data = {str(i): [x] for i, x in enumerate(xs)}
        else:
            labels = [str(v) for v in np.asarray(y)]
            if len(labels) != len(xs):
                raise DataError(f"y: expected {len(xs)} labels (one per recording), got {len(labels)}")
            data = {}
            for x, lab in zip(xs, labels):
                data.setdefault(lab, []).append(x)
        self.model_ = self._train(data)
        return self

    def predict(self, X: Any, horizon: Optional[int] = None) -> List[NDArray[np.float64]]:
        """The next ``horizon`` rows (default: the ``horizon`` parameter) after each prefix."""
        check_is_fitted(self, "model_")
        h = self.horizon if horizon is None else horizon
        return [self.model_.forecast(x, horizon=h) for x in _recordings(X)]

    def score(self, X: Any, y: Optional[ArrayLike] = None) -> float:
        """Minus the mean ADE of each recording's last ``horizon`` rows forecast from the rows
        before them. ``y`` (labels, as in ``fit``) is not needed and is ignored."""
        xs = _recordings(X)
        h = self.horizon
        short = [i for i, x in enumerate(xs) if len(x) < h + 2]
        if short:
            raise DataError(
                f"X[{short[0]}]: {len(xs[short[0]])} rows, need at least horizon + 2 = {h + 2} to score"
            )
        ahead = self.predict([x[:-h] for x in xs], horizon=h)
        return -float(np.mean([np.linalg.norm(p - x[-h:], axis=1).mean() for p, x in zip(ahead, xs)]))
