"""scikit-learn's estimator contract, kept without scikit-learn at run time.

What scikit-learn's tools rely on (``clone``, ``GridSearchCV``, ``Pipeline``,
``cross_val_score``), as its developer guide defines it:

- ``__init__`` only stores its keyword arguments, unchanged, under their own
  names; checking them is ``fit``'s job, so ``clone`` and ``set_params`` never
  fail on a value that ``fit`` would reject.
- ``get_params`` / ``set_params`` read and write exactly those arguments
  (``set_params(a__b=v)`` reaches a nested estimator's ``b``).
- What ``fit`` learns ends in ``_``; before ``fit``, prediction raises
  ``NotFittedError`` -- scikit-learn's own class when it is importable (so
  ``except sklearn.exceptions.NotFittedError`` works), else one with the same
  two bases, ``ValueError`` and ``AttributeError``.
- ``__sklearn_tags__`` describes the estimator to scikit-learn (called only by
  scikit-learn, so it may import it).
"""

from __future__ import annotations

import inspect
from typing import Any

from doorlog.errors import DoorlogError


class InvalidParameter(DoorlogError, ValueError):
    """A constructor argument that ``fit`` cannot use (a ValueError, as in scikit-learn)."""


class InvalidInput(DoorlogError, ValueError):
    """Data a learner cannot use: none, mismatched lengths, values it does not know."""


class NotFittedError(ValueError, AttributeError):
    """Used before ``fit``; scikit-learn's own class is raised instead when installed."""


def not_fitted(estimator: object) -> Exception:
    """The error for an estimator used before ``fit`` (see the module docstring)."""
    message = (f"This {type(estimator).__name__} instance is not fitted yet. Call 'fit' "
               "with appropriate arguments before using this estimator.")
    try:
        from sklearn.exceptions import NotFittedError as SklearnNotFitted
    except ImportError:
        return NotFittedError(message)
    return SklearnNotFitted(message)


class Estimator:
    """``get_params``, ``set_params``, ``repr`` and tags from ``__init__``'s signature."""

    _estimator_type = "classifier"
    """scikit-learn before 1.6 reads this instead of the tags."""

    @classmethod
    def _parameter_names(cls) -> list[str]:
        signature = inspect.signature(cls.__init__)
        return sorted(name for name, p in signature.parameters.items()
                      if name != "self" and p.kind is not p.VAR_KEYWORD)

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor's arguments by name (with ``deep``, also those of any
        argument that is itself an estimator, as ``name__argument``)."""
        params = {}
        for name in self._parameter_names():
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                params.update((f"{name}__{k}", v) for k, v in value.get_params().items())
            params[name] = value
        return params

    def set_params(self, **params: Any) -> Estimator:
        """Set constructor arguments (checked by the next ``fit``); returns self."""
        valid = self._parameter_names()
        nested: dict[str, dict[str, Any]] = {}
        for key, value in params.items():
            name, _, sub = key.partition("__")
            if name not in valid:
                raise InvalidParameter(f"Invalid parameter {name!r} for estimator "
                                       f"{type(self).__name__}; valid parameters are: "
                                       f"{', '.join(valid)}")
            if sub:
                nested.setdefault(name, {})[sub] = value
            else:
                setattr(self, name, value)
        for name, sub_params in nested.items():
            getattr(self, name).set_params(**sub_params)
        return self

    def __repr__(self) -> str:
        signature = inspect.signature(type(self).__init__)
        changed = [f"{name}={getattr(self, name)!r}" for name, p in signature.parameters.items()
                   if name != "self" and p.default is not p.empty
                   and not _same(getattr(self, name), p.default)]
        return f"{type(self).__name__}({', '.join(changed)})"

    def __sklearn_tags__(self):
        from sklearn.utils import ClassifierTags, InputTags, Tags, TargetTags

        return Tags(estimator_type="classifier",
                    target_tags=TargetTags(required=True, two_d_labels=True,
                                           multi_output=True, single_output=False),
                    classifier_tags=ClassifierTags(multi_class=True),
                    input_tags=InputTags(two_d_array=True, dict=True))


def _same(value: object, default: object) -> bool:
    try:
        return bool(value == default) and type(value) is type(default)
    except (TypeError, ValueError):
        return False
