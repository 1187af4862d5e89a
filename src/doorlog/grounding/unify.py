"""Unification, substitution and renaming over ``doorlog.terms``.

Bindings are a plain ``dict`` from ``Var`` to term in triangular form (a bound
value may mention variables bound elsewhere in the same dict).  All walks use
explicit stacks, so terms of any depth are fine.

>>> from doorlog.terms import Term, Var, Number
>>> X, Y = Var("X"), Var("Y")
>>> b = {}
>>> unify(Term("f", (X, Number(1))), Term("f", (Term("a"), Y)), b)
True
>>> str(substitute(Term("g", (X, Y)), b))
'g(a,1)'
"""

from __future__ import annotations

from doorlog.terms import Number, Term, Term_, Var

Bindings = dict[Var, Term_]


def walk(term: Term_, bindings: Bindings) -> Term_:
    """Follow variable bindings until a non-variable or an unbound variable."""
    while type(term) is Var and term in bindings:
        term = bindings[term]
    return term


def unify(a: Term_, b: Term_, bindings: Bindings, lenient_quotes: bool = False) -> bool:
    """Extend ``bindings`` so that ``a`` and ``b`` become equal; False if impossible.

    ``bindings`` may be partly extended on failure: pass a copy when the old
    bindings must survive.  ``lenient_quotes`` lets ``'plain'`` unify with
    ``plain`` (ProbLog's ``=/2``); clause matching keeps them apart.  With the
    occurs check, ``X = f(X)`` fails instead of building an infinite term.
    """
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        x = walk(x, bindings)
        y = walk(y, bindings)
        if x is y:
            continue
        tx, ty = type(x), type(y)
        if tx is Var or ty is Var:
            var, value = (x, y) if tx is Var else (y, x)
            if type(value) is Term and not value.ground and _occurs(var, value, bindings):
                return False
            bindings[var] = value
        elif tx is Term and ty is Term:
            if x.functor != y.functor or len(x.args) != len(y.args):
                return False
            if x.quoted != y.quoted and not lenient_quotes:
                return False
            stack.extend(zip(x.args, y.args, strict=True))
        elif x != y:
            return False
    return True


def _occurs(var: Var, term: Term_, bindings: Bindings) -> bool:
    stack = [term]
    while stack:
        t = walk(stack.pop(), bindings)
        if t is var:
            return True
        if type(t) is Term and not t.ground:
            stack.extend(t.args)
    return False


def substitute(term: Term_, bindings: Bindings) -> Term_:
    """The term with every bound variable replaced by its value, all the way down."""
    if not bindings:
        return term
    return _rebuild(term, lambda v: _lookup(v, bindings), expand_values=True)


def _lookup(var: Var, bindings: Bindings) -> Term_ | None:
    value = walk(var, bindings)
    return None if value is var else value


def rename(term: Term_, mapping: dict[Var, Var]) -> Term_:
    """The term with its variables replaced by fresh ones (recorded in ``mapping``)."""

    def fresh(var: Var) -> Var:
        new = mapping.get(var)
        if new is None:
            new = mapping[var] = Var(var.name)
        return new

    return _rebuild(term, fresh)


def _rebuild(term: Term_, replace, expand_values: bool = False) -> Term_:
    """Rebuild ``term`` bottom-up, replacing each variable ``v`` by ``replace(v)``.

    ``replace`` returns a term, or None to keep the variable.  With
    ``expand_values`` the returned term is itself rebuilt (for triangular
    bindings).  Subterms that do not change are shared, not copied.
    """
    if type(term) is not Var and (type(term) is not Term or not term.args):
        return term
    results: list[Term_] = []
    # ("visit", t) expands t; ("build", t) assembles t from its rebuilt args.
    stack: list[tuple[bool, Term_]] = [(False, term)]
    while stack:
        built, t = stack.pop()
        if built:
            n = len(t.args)
            args = tuple(results[-n:])
            del results[-n:]
            if all(new is old for new, old in zip(args, t.args, strict=True)):
                results.append(t)
            else:
                results.append(Term(t.functor, args, t.quoted, t.location))
        elif type(t) is Var:
            value = replace(t)
            if value is None:
                results.append(t)
            elif expand_values:
                stack.append((False, value))
            else:
                results.append(value)
        elif type(t) is Term and t.args:
            stack.append((True, t))
            stack.extend((False, arg) for arg in reversed(t.args))
        else:
            results.append(t)
    return results[0]


def variant_key(term: Term_) -> Term_:
    """A canonical form of ``term`` equal for all its variants (same up to renaming).

    Variables are replaced by ``'$VAR'(i)`` terms numbered in order of first
    occurrence, so the key is hashable and equal for ``f(X, Y, X)`` and
    ``f(A, B, A)``.
    """
    numbering: dict[Var, Term_] = {}

    def number(var: Var) -> Term_:
        key = numbering.get(var)
        if key is None:
            key = numbering[var] = Term("$VAR", (Number(len(numbering)),))
        return key

    return _rebuild(term, number)
