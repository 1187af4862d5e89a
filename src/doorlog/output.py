"""ProbLog's text layouts for query results, shared by both command lines
(``doorlog.cli`` and ``doorlog.learn_cli``), which would otherwise import each other."""

from __future__ import annotations

__all__ = ["format_probability", "format_prolog", "format_results", "prolog_float"]


def format_probability(value: float) -> str:
    """ProbLog's text format for a probability: 8 significant digits, padded to 10."""
    return f"{value:.8g}".ljust(10)


def format_results(results: dict[str, float]) -> str:
    """ProbLog's text layout: atoms right-aligned and sorted, ``:``, a tab, the value."""
    if not results:
        return "\n"
    width = max(len(name) for name in results)
    lines = [f"{name:>{width}}:\t{format_probability(p)}"
             for name, p in sorted(results.items())]
    return "\n".join(lines) + "\n"


def format_prolog(results: dict[str, float]) -> str:
    """ProbLog's ``--format prolog``, in query order: 15 significant digits, so
    float noise does not show (``0.9744``, not ``0.9743999999999999``)."""
    return "".join(f"problog_result({name}, {prolog_float(p)}).\n"
                   for name, p in results.items())


def prolog_float(value: float) -> str:
    """A float as Prolog writes it, to 15 significant digits: ``1.0``, ``0.18``, ``1e-05``."""
    text = f"{value:.15g}"
    return text if any(c in text for c in ".en") else text + ".0"
