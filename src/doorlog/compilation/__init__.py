"""The layer between grounding and knowledge compilation.

It turns (an independent part of) a ground program into the compilers'
``Formula`` (:mod:`.translate`), with the variables in one of the orders of
:mod:`.orders`; tries orders under node budgets (:mod:`.portfolio`); and
keeps compiled circuits for programs of the same structure (:mod:`.cache`).
It knows ground programs and the circuit interface; :mod:`doorlog.kc` knows
neither grounding nor this layer.
"""

from doorlog.compilation.cache import CircuitCache
from doorlog.compilation.portfolio import DEFAULT_PORTFOLIO, Attempt, Portfolio
from doorlog.compilation.translate import formula_for

__all__ = ["DEFAULT_PORTFOLIO", "Attempt", "CircuitCache", "Portfolio", "formula_for"]
