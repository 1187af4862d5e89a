"""The door theories: where a theory's file is, what makes a program a door
model, and each theory ground and compiled once (:class:`TheoryCache`), for the
estimator in :mod:`doorlog.door.model` to reweight at every fit."""

from __future__ import annotations

import pathlib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources

from doorlog.batch import BatchQuery
from doorlog.door.features import FEATURES
from doorlog.door.supports import (
    ACTION_ATOMS,
    FEATURE_ATOMS,
    POINT_ATOMS,
    LearntCounts,
    parameter_values,
)
from doorlog.errors import DoorlogError
from doorlog.lfi.parameters import find_parameters
from doorlog.program import Program

__all__ = ["DOOR_PREDICATES", "THEORIES", "CompiledTheory", "NotADoorModel", "TheoryCache",
           "TheoryNotFound", "check_door_model", "is_theory_file", "model_batch",
           "predict_batch", "theory_path"]

THEORIES: tuple[str, ...] = ("door", "door_paper")
"""The theories shipped with the package, by name (``door`` is the default)."""

DOOR_PREDICATES: tuple[str, ...] = ("action", "action_point", *FEATURES)
"""What a door model defines (each with arity 1): the labels and the features."""

class TheoryNotFound(DoorlogError):
    """A theory that is neither a readable file nor a shipped theory's name."""


class NotADoorModel(DoorlogError):
    """A program that does not define the door model's predicates."""

def theory_path(theory: str | pathlib.Path) -> pathlib.Path:
    """The file of a theory given as a path, or as a shipped name (``door``,
    ``door_paper``, ``door.pl``, ``theories/door.pl``) when no such file exists.

    Shipped theories live inside the package, so an installed doorlog finds
    them from any working directory.
    """
    path = pathlib.Path(theory)
    if path.is_file():
        return path
    name = path.name[:-3] if path.name.endswith(".pl") else path.name
    if name in THEORIES:
        return pathlib.Path(str(resources.files("doorlog") / "theories" / f"{name}.pl"))
    raise TheoryNotFound(f"no theory file {theory} (shipped theories: {', '.join(THEORIES)})")


def is_theory_file(path: pathlib.Path) -> bool:
    """Whether the file is a theory to learn (it has ``t(...)`` parameters), not a
    learnt model."""
    return bool(find_parameters(Program.from_file(path).db)[0])


def check_door_model(program: Program, name: str) -> None:
    """Raise NotADoorModel unless ``program`` defines every DOOR_PREDICATES/1."""
    for predicate in DOOR_PREDICATES:
        if (predicate, 1) not in program.db:
            raise NotADoorModel(f"{name} is not a door model: it defines no {predicate}/1")

def model_batch(text: str, name: str, knowledge: str) -> BatchQuery:
    """The prediction batch of a learnt program's text."""
    program = Program.from_string(text, name=name)
    check_door_model(program, name)
    return predict_batch(program, knowledge)


# --- the theories, compiled once per process -------------------------------------------

@dataclass(frozen=True)
class CompiledTheory:
    """A theory, parsed, and its queries ground and compiled at EM's start
    values.  They do not depend on the doors, so a :class:`TheoryCache` builds
    them once per theory, and a fit reweights them instead of parsing,
    grounding and compiling its learnt and smoothed programs."""

    program: Program
    counts: LearntCounts
    """The training-door check; reweighted, the learnt model's supports."""
    predict: BatchQuery
    """Reweighted, the smoothed model's predictions."""


class TheoryCache:
    """Theories ground and compiled, by (theory text, seed, knowledge compiler).

    A :class:`DoorModel` given none makes its own at ``fit``; models given one
    (the splits of an experiment) build each theory once between them.  Its
    theories are never changed after they are built, so copies of a model
    (scikit-learn's ``clone``) share the cache, and a pickled model carries
    an empty one.
    """

    def __init__(self) -> None:
        self._theories: dict[tuple[str, int, str], CompiledTheory] = {}

    def theory(self, path: pathlib.Path, source: str, seed: int, knowledge: str) -> CompiledTheory:
        key = (source, seed, knowledge)
        if key not in self._theories:
            program = Program.from_file(path)
            parameters = list(find_parameters(program.db, seed)[0].values())
            counts = LearntCounts(source, parameters, knowledge)
            self._theories[key] = CompiledTheory(program, counts, predict_batch(
                program, knowledge, counts.batch.circuit.order, parameter_values(parameters)))
        return self._theories[key]

    def __deepcopy__(self, memo: dict[int, object]) -> TheoryCache:
        return self

    def __getstate__(self) -> dict:
        return {"_theories": {}}


def predict_batch(program: Program, knowledge: str, prefer: str | None = None,
                   learnable: Mapping[int, float] | None = None) -> BatchQuery:
    """P(action), P(action point) given the features and, optionally, the action."""
    return BatchQuery(program, ACTION_ATOMS + POINT_ATOMS, FEATURE_ATOMS + ACTION_ATOMS,
                      knowledge, prefer, learnable)

