"""Builtins on lists: ``length/2``, the sorts (standard order of terms), and the
one-step cases of library(lists)' ``numlist/3`` and ``sum_list/2``."""

from __future__ import annotations

from collections.abc import Callable, Iterator

from doorlog.errors import CallModeError, InvalidArgumentType
from doorlog.grounding.arithmetic import evaluate, number_term
from doorlog.grounding.builtins import (
    Args,
    argument_error,
    builtin,
    check_mode,
    is_int,
    unified,
)
from doorlog.grounding.standard_order import sort_terms
from doorlog.grounding.unify import Bindings
from doorlog.terms import (
    NIL,
    Number,
    Term,
    Term_,
    Var,
    format_term,
    list_items,
    make_list,
)

# --- lists --------------------------------------------------------------------------


@builtin("length", 2)
def length(args: Args, goal: Term) -> Iterator[Bindings]:
    """ProbLog's modes: a proper list, or a partial list and a length (negative fails).

    ``length(L, N)`` with both open is an error, as in ProbLog, never an endless enumeration.
    """
    lst, n = args
    items, _ = list_items(lst)
    if check_mode(args, ["Li", "Lv", "li", "vi"], goal) < 2:
        return unified((n, Number(len(items))))
    missing = n.value - len(items)
    if missing < 0:
        return iter(())
    return unified((lst, make_list([*items, *(Var() for _ in range(missing))])))


@builtin("$numlist", 3)
def numlist(args: Args, goal: Term) -> Iterator[Bindings]:
    """``numlist/3`` of two integers in one step: library(lists) calls it when both
    bounds are integers, where its clauses (one call per element) give exactly
    this list, or fail if the low bound is above the high one; it fails
    otherwise, and the library's clauses answer."""
    low, high, lst = args
    if not (is_int(low) and is_int(high)) or low.value > high.value:
        return iter(())
    return unified((lst, make_list([Number(i) for i in range(low.value, high.value + 1)])))


@builtin("$sum_numbers", 2)
def sum_numbers(args: Args, goal: Term) -> Iterator[Bindings]:
    """The sum of a proper list of numbers in one step, added left to right from
    0 by ``is/2``'s own ``+`` and rounding, as library(lists)' ``sum_list/2``
    clauses give it; fails for anything else (a partial list, an element to
    evaluate), which the library's clauses then answer, errors included."""
    items, tail = list_items(args[0])
    if tail != NIL or any(type(item) is not Number for item in items):
        return iter(())
    total: Term_ = Number(0)
    for item in items:
        total = number_term(evaluate(Term("+", (total, item)), goal.location))
    return unified((args[1], total))


def _sorted(args: Args, goal: Term, mode: str = "L*", **how) -> Iterator[Bindings]:
    """Unify the last argument with the list argument (``L`` in ``mode``) sorted ``how``."""
    check_mode(args, [mode], goal)
    items = list_items(args[mode.index("L")])[0]
    return unified((args[-1], make_list(sort_terms(items, **how))))


@builtin("sort", 2, tests_instantiation=True)
def sort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Standard order without duplicates (variables stay distinct)."""
    return _sorted(args, goal, unique=True)


@builtin("msort", 2, tests_instantiation=True)
def msort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Standard order, keeping duplicates (not in ProbLog; SWI's msort/2)."""
    return _sorted(args, goal)


def _argument_key(position: int, goal: Term, signature: str = "") -> Callable[[Term_], Term_]:
    """The subterm an item sorts on: argument ``position`` (of a ``signature`` term)."""

    def key(item: Term_) -> Term_:
        if type(item) is Term and len(item.args) >= position and (
            not signature or item.signature == signature
        ):
            return item.args[position - 1]
        raise argument_error(goal, f"cannot sort {format_term(item)} on argument {position}",
                              CallModeError if type(item) is Var else InvalidArgumentType)

    return key


@builtin("keysort", 2, tests_instantiation=True)
def keysort(args: Args, goal: Term) -> Iterator[Bindings]:
    """Stable sort of Key-Value pairs on Key (not in ProbLog; ISO keysort/2)."""
    return _sorted(args, goal, key=_argument_key(1, goal, "-/2"))


@builtin("sort", 4, tests_instantiation=True)
def sort4(args: Args, goal: Term) -> Iterator[Bindings]:
    """``sort(Key, Order, List, Sorted)`` as in SWI (not in ProbLog); stable."""
    key, order = args[0], args[1]
    check_mode(args, ["iaL*"], goal)
    if key.value < 0 or order.functor not in ("@<", "@>", "@=<", "@>="):
        raise argument_error(goal, "expected Key >= 0 and Order one of @< @> @=< @>=",
                              InvalidArgumentType)
    return _sorted(args, goal, "iaL*", unique=order.functor in ("@<", "@>"),
                   descending=order.functor in ("@>", "@>="),
                   key=_argument_key(key.value, goal) if key.value else None)


def _groups(pairs: list[tuple[Term_, Term_]]) -> dict[Term_, list[Term_]]:
    """Values by group, groups in order of first appearance."""
    grouped: dict[Term_, list[Term_]] = {}
    for group, value in pairs:
        grouped.setdefault(group, []).append(value)
    return grouped


def _enumerated(grouped: dict[Term_, list[Term_]], group: Term_,
                values: Term_) -> Iterator[Bindings]:
    for key, members in grouped.items():
        yield from unified((group, key), (values, make_list(members)))


@builtin("enum_groups", 3)
def enum_groups3(args: Args, goal: Term) -> Iterator[Bindings]:
    """``enum_groups(+Pairs, ?Group, ?Values)``: for each group of the ``G-V`` (or
    ``(G, V)``) pairs, its values in order; the groups in order of first appearance."""
    check_mode(args, ["L**"], goal)
    pairs = []
    for item in list_items(args[0])[0]:
        if not (type(item) is Term and item.arity == 2):
            raise argument_error(goal, f"expected G-V pairs, not {format_term(item)}",
                                 InvalidArgumentType)
        pairs.append(item.args)
    return _enumerated(_groups(pairs), args[1], args[2])


@builtin("enum_groups", 4)
def enum_groups4(args: Args, goal: Term) -> Iterator[Bindings]:
    """``enum_groups(+Groups, +Values, ?Group, ?GroupValues)``: the same over two lists."""
    check_mode(args, ["LL**"], goal)
    groups, values = list_items(args[0])[0], list_items(args[1])[0]
    if len(groups) != len(values):
        raise argument_error(goal, "the lists of groups and values differ in length",
                             InvalidArgumentType)
    return _enumerated(_groups(list(zip(groups, values, strict=True))), args[2], args[3])
