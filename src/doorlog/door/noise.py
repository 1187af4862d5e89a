"""Uncertain detections: a Gaussian noise model on the boxes, and the
distribution it gives the five discretised features.

The noise model (the paper's future work): each detected box coordinate is
the true one plus independent Gaussian noise, whose standard deviation is
given per box (:class:`BoxSigma`) either in pixels or as a fraction of that
box's size -- ``0.05`` is 5 % of the box's width for its x coordinates and of
its height for its y coordinates -- and per coordinate when the detector
gives one.  Reading the detected box as the centre of that Gaussian (a flat
prior on where the true box is), the true box is distributed around it, and
so are its features.

The features share coordinates (the handle's width enters ``aspect_ratio``
and ``rel_width``; the door's width ``rel_width`` and ``x_pos``; ...), so
they are not independent under noise.  Each single feature's distribution is
closed-form (a ratio below a cut point is a linear combination of Gaussian
coordinates below 0: :func:`feature_marginals`), but the joint over the 405
value combinations is a Gaussian orthant probability with no closed form, so
:func:`feature_distribution` estimates it by Monte Carlo: ``SAMPLES`` draws,
the same standard-normal draws (from ``seed``) for every door, so a door's
distribution depends on that door alone.  Each combination's probability
then has a standard error of at most ``0.5 / sqrt(SAMPLES)`` (0.0078 for
4,096 draws); a door with no noise gets its one combination exactly.
Draws that turn a box inside out (a width or height <= 0) are rejected: the
detector's box is a box.

What the joint is used for (:mod:`doorlog.door.soft`): it is the detection's
likelihood of each feature combination, virtual evidence for the theory.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from doorlog.door.features import (
    FEATURE_VALUES,
    FEATURES,
    Thresholds,
    feature_codes,
)
from doorlog.errors import DoorlogError

if TYPE_CHECKING:
    from doorlog.door.data import DoorTable

SAMPLES = 4096
"""Monte Carlo draws per door (each combination's standard error <= 0.0078)."""

COMBINATIONS: np.ndarray = np.array(list(itertools.product(
    *(range(len(values)) for values in FEATURE_VALUES.values()))), dtype=np.int64)
"""``(405, 5)``: every combination of feature codes, in mixed-radix order of
``FEATURES`` (the last feature varying fastest); a distribution's columns."""

COMBINATIONS.setflags(write=False)

_RADIX = np.array([math.prod(len(FEATURE_VALUES[f]) for f in FEATURES[i + 1:])
                   for i in range(len(FEATURES))], dtype=np.int64)
_RADIX.setflags(write=False)

BOXES = ("door", "handle")
SIGMA_COLUMNS = tuple(f"{box}_sigma" for box in BOXES)
"""Optional CSV / DataFrame columns: a door's own sigma per box (``BoxSigma.parse``)."""

__all__ = ["BOXES", "COMBINATIONS", "SAMPLES", "SIGMA_COLUMNS", "BadSigma", "BoxSigma",
           "NoiseModel", "combination_index", "feature_distribution", "feature_marginals",
           "perturb"]


class BadSigma(DoorlogError, ValueError):
    """A standard deviation that cannot be used (what was given, and where); a
    ValueError, as scikit-learn expects of a bad ``box_sigma``."""


@dataclass(frozen=True)
class BoxSigma:
    """One box's noise: the standard deviation of ``xmin, ymin, xmax, ymax``, in
    pixels or (``pixels=False``) as fractions of the box's width (x) and height (y)."""

    values: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    pixels: bool = False

    @classmethod
    def parse(cls, value: object, where: str = "sigma") -> BoxSigma:
        """``0.05`` (5 % of the box's size), ``"3px"`` (3 pixels), ``"1,2,1,2px"``
        (per coordinate), or a BoxSigma; ``where`` names the value in errors."""
        if isinstance(value, BoxSigma):
            return value
        if isinstance(value, bool):
            raise BadSigma(f"{where}: expected a number, got {value!r}")
        if isinstance(value, int | float):
            return cls._checked((float(value),) * 4, False, where)
        if isinstance(value, tuple | list) and len(value) == 4:
            return cls._checked(tuple(value), False, where)
        if isinstance(value, str):
            text = value.strip()
            pixels = text.endswith("px")
            parts = re.split(r"\s*,\s*", text[:-2] if pixels else text)
            try:
                numbers = tuple(float(part) for part in parts)
            except ValueError:
                numbers = ()
            if len(numbers) in (1, 4):
                return cls._checked(numbers * (4 // len(numbers)), pixels, where)
        raise BadSigma(f"{where}: expected a number, 4 comma-separated numbers, or either "
                       f"with 'px' for pixels, got {value!r}")

    @classmethod
    def _checked(cls, values: tuple, pixels: bool, where: str) -> BoxSigma:
        for v in values:
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 <= v < math.inf:
                raise BadSigma(f"{where}: a standard deviation must be a number >= 0, "
                               f"got {v!r}")
        return cls(tuple(float(v) for v in values), pixels)

    def in_pixels(self, boxes: np.ndarray) -> np.ndarray:
        """``(n, 4)`` standard deviations in pixels for ``(n, 4)`` boxes."""
        sigma = np.broadcast_to(np.asarray(self.values, dtype=float), boxes.shape)
        if self.pixels:
            return sigma.copy()
        size = np.column_stack([boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]])
        return sigma * size[:, [0, 1, 0, 1]]


@dataclass(frozen=True)
class NoiseModel:
    """The noise of both boxes (the same model for every door, unless a door's
    own ``door_sigma`` / ``handle_sigma`` columns say otherwise)."""

    door: BoxSigma = BoxSigma()
    handle: BoxSigma = BoxSigma()

    @classmethod
    def parse(cls, value: object, where: str = "box_sigma") -> NoiseModel:
        """None or 0 (no noise), one sigma for both boxes (see ``BoxSigma.parse``),
        a ``{"door": ..., "handle": ...}`` mapping, or a NoiseModel."""
        if value is None:
            return cls()
        if isinstance(value, NoiseModel):
            return value
        if isinstance(value, Mapping):
            unknown = set(value) - set(BOXES)
            if unknown:
                raise BadSigma(f"{where}: unknown box {sorted(unknown)[0]!r} (boxes: door, "
                               "handle)")
            return cls(*(BoxSigma.parse(value.get(box, 0.0), f"{where}[{box!r}]")
                         for box in BOXES))
        sigma = BoxSigma.parse(value, where)
        return cls(sigma, sigma)

    @property
    def exact(self) -> bool:
        """No noise at all: every door's features are what the boxes show."""
        return not any(self.door.values) and not any(self.handle.values)

    def in_pixels(self, boxes: np.ndarray) -> np.ndarray:
        """``(n, 8)`` standard deviations in pixels, in ``BOX_COLUMNS`` order."""
        boxes = np.asarray(boxes, dtype=float).reshape(-1, 8)
        return np.column_stack([self.door.in_pixels(boxes[:, :4]),
                                self.handle.in_pixels(boxes[:, 4:])])


def door_sigmas(table: DoorTable, noise: NoiseModel) -> np.ndarray:
    """``(n, 8)`` pixel sigmas of a :class:`~doorlog.door.data.DoorTable`'s doors:
    ``noise``, except where a door's own sigma column is filled in."""
    sigmas = noise.in_pixels(table.boxes)
    for b, column in enumerate(SIGMA_COLUMNS):
        for i, value in enumerate(table.extra.get(column, ())):
            if value is None or (isinstance(value, str) and not value.strip()):
                continue
            own = BoxSigma.parse(value, table.names.where(i, column))
            sigmas[i, 4 * b:4 * b + 4] = own.in_pixels(table.boxes[i:i + 1, 4 * b:4 * b + 4])
    return sigmas


def combination_index(codes: np.ndarray) -> np.ndarray:
    """Each ``(n, 5)`` row of feature codes' column in a distribution."""
    return np.asarray(codes, dtype=np.int64).reshape(-1, len(FEATURES)) @ _RADIX


def feature_distribution(boxes: np.ndarray, sigmas: np.ndarray, thresholds: Thresholds,
                         samples: int = SAMPLES, seed: int = 0) -> np.ndarray:
    """``(n, 405)``: each door's probability of every feature combination
    (columns in ``COMBINATIONS`` order) under Gaussian noise of ``sigmas``
    pixels on its ``(n, 8)`` boxes; exact for a door without noise, else
    ``samples`` seeded Monte Carlo draws (see the module docstring)."""
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 8)
    sigmas = np.asarray(sigmas, dtype=float).reshape(boxes.shape)
    result = np.zeros((len(boxes), len(COMBINATIONS)))
    draws = np.random.default_rng(seed).standard_normal((samples, 8))
    for i, (box, sigma) in enumerate(zip(boxes, sigmas, strict=True)):
        if not sigma.any():
            result[i, combination_index(feature_codes(box[None], thresholds))[0]] = 1.0
            continue
        noisy = box + draws * sigma
        noisy = noisy[(noisy[:, 2] > noisy[:, 0]) & (noisy[:, 3] > noisy[:, 1])
                      & (noisy[:, 6] > noisy[:, 4]) & (noisy[:, 7] > noisy[:, 5])]
        if not len(noisy):
            raise BadSigma(f"door {i}: the noise turns every sampled box inside out")
        counts = np.bincount(combination_index(feature_codes(noisy, thresholds)),
                             minlength=len(COMBINATIONS))
        result[i] = counts / len(noisy)
    return result


def feature_marginals(boxes: np.ndarray, sigmas: np.ndarray,
                      thresholds: Thresholds) -> dict[str, np.ndarray]:
    """Each feature's exact distribution, ``(n, values)``, under the noise (boxes
    not conditioned to stay the right way round: a difference below 1e-6 for
    sigmas under 20 % of the box).

    Every feature compares a linear combination of coordinates with a cut:
    ``w / h <= c`` iff ``w - c h <= 0`` (``h > 0``), and a linear combination
    of independent Gaussians is Gaussian.
    """
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 8)
    var = np.asarray(sigmas, dtype=float).reshape(boxes.shape) ** 2
    dx0, dy0, dx1, dy1, hx0, hy0, hx1, hy1 = range(8)

    def below(c: float, coefficients: dict[int, float]) -> np.ndarray:
        """P(sum of coefficient * coordinate <= 0)."""
        mean = sum(k * boxes[:, j] for j, k in coefficients.items())
        sd = np.sqrt(sum(k * k * var[:, j] for j, k in coefficients.items()))
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(sd > 0, -mean / np.where(sd > 0, sd, 1.0),
                         np.where(mean <= 0, np.inf, -np.inf))
        return 0.5 * (1.0 + np.vectorize(math.erf)(z / math.sqrt(2.0)))

    linear = {
        "aspect_ratio": lambda c: {hx1: 1, hx0: -1, hy1: -c, hy0: c},
        "rel_width": lambda c: {hx1: 1, hx0: -1, dx1: -c, dx0: c},
        "rel_height": lambda c: {hy1: 1, hy0: -1, dy1: -c, dy0: c},
        "x_pos": lambda c: {hx0: 0.5, hx1: 0.5, dx0: c - 1, dx1: -c},
        "y_pos": lambda c: {hy0: 0.5, hy1: 0.5, dy0: c - 1, dy1: -c},
    }
    result = {}
    for feature in FEATURES:
        cdf = [np.zeros(len(boxes))] + [below(c, linear[feature](c))
                                        for c in getattr(thresholds, feature)]
        cdf.append(np.ones(len(boxes)))
        result[feature] = np.diff(np.column_stack(cdf), axis=1)
    return result


def marginals_of(distribution: np.ndarray) -> dict[str, np.ndarray]:
    """Each feature's distribution, ``(n, values)``, summed out of a joint one."""
    return {feature: np.column_stack([distribution[:, COMBINATIONS[:, f] == v].sum(axis=1)
                                      for v in range(len(FEATURE_VALUES[feature]))])
            for f, feature in enumerate(FEATURES)}


def perturb(boxes: np.ndarray, sigma: float, seed: int) -> np.ndarray:
    """The boxes with Gaussian noise of ``sigma`` times each box's size added
    to every coordinate (one seeded draw per coordinate), each box kept the
    right way round (a coordinate pair that would cross is redrawn)."""
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 8)
    sigmas = NoiseModel.parse(sigma).in_pixels(boxes)
    rng = np.random.default_rng(seed)
    noisy = boxes + rng.standard_normal(boxes.shape) * sigmas
    for _ in range(100):
        bad = ~((noisy[:, 2] > noisy[:, 0]) & (noisy[:, 3] > noisy[:, 1])
                & (noisy[:, 6] > noisy[:, 4]) & (noisy[:, 7] > noisy[:, 5]))
        if not bad.any():
            return noisy
        noisy[bad] = boxes[bad] + rng.standard_normal((int(bad.sum()), 8)) * sigmas[bad]
    raise BadSigma(f"sigma {sigma}: the noise keeps turning boxes inside out")
