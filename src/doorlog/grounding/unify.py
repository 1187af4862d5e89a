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

from doorlog.terms import Number, Term, Term_, Var, variables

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
            if x.ground and y.ground and not lenient_quotes:
                if x != y:  # compared by cached hash first
                    return False
                continue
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


SHALLOW = 100
"""How deep the recursive walks go before the explicit-stack one takes over: terms
are mostly shallow once their ground parts are skipped, and there recursion is
the faster walk (benchmarks/README.md); a deep term (a long list of variables)
costs one abandoned attempt."""


class _TooDeep(Exception):
    pass


def numbered(terms: tuple[Term_, ...]) -> tuple[Term_, ...]:
    """The terms with their variables named X1, X2, ... by first occurrence
    across them, as ProbLog prints an answer or a write/N call's arguments."""
    names: dict[Var, Var] = {}
    for term in terms:
        for var in variables(term):
            names.setdefault(var, Var(f"X{len(names) + 1}"))
    return tuple(substitute(term, names) for term in terms) if names else terms


def substitute(term: Term_, bindings: Bindings) -> Term_:
    """The term with every bound variable replaced by its value, all the way down."""
    if not bindings or (type(term) is Term and term.ground):
        return term
    try:
        return _substitute(term, bindings, 0)
    except _TooDeep:
        return _rebuild(term, lambda v: _lookup(v, bindings), expand_values=True)


def _substitute(term: Term_, bindings: Bindings, depth: int) -> Term_:
    kind = type(term)
    if kind is Var:
        value = bindings.get(term)
        if value is None:
            return term
        while type(value) is Var:
            term, value = value, bindings.get(value)
            if value is None:
                return term
        if type(value) is Term and not value.ground:
            return _substitute(value, bindings, depth + 1)
        return value
    if kind is not Term or term.ground:
        return term
    if depth > SHALLOW:
        raise _TooDeep
    changed = False
    args = []
    for arg in term.args:
        kind = type(arg)
        if kind is Var or (kind is Term and not arg.ground):
            new = _substitute(arg, bindings, depth + 1)
            changed = changed or new is not arg
            args.append(new)
        else:
            args.append(arg)
    return Term(term.functor, tuple(args), term.quoted, term.location) if changed else term


def _replace_variables(term: Term_, replace, depth: int) -> Term_:
    """``term`` with each variable ``v`` replaced by ``replace(v)`` (recursively)."""
    kind = type(term)
    if kind is Var:
        return replace(term)
    if kind is not Term or term.ground:
        return term
    if depth > SHALLOW:
        raise _TooDeep
    args = []
    for arg in term.args:
        kind = type(arg)
        if kind is Var:
            args.append(replace(arg))
        elif kind is Term and not arg.ground:
            args.append(_replace_variables(arg, replace, depth + 1))
        else:
            args.append(arg)
    return Term(term.functor, tuple(args), term.quoted, term.location)


def _map_variables(term: Term_, replace) -> Term_:
    try:
        return _replace_variables(term, replace, 0)
    except _TooDeep:
        return _rebuild(term, replace)


def _lookup(var: Var, bindings: Bindings) -> Term_ | None:
    value = walk(var, bindings)
    return None if value is var else value


def rename(term: Term_, mapping: dict[Var, Var]) -> Term_:
    """The term with its variables replaced by fresh ones (recorded in ``mapping``)."""
    if type(term) is Term and term.ground:
        return term
    try:
        return _renamed(term, mapping, 0)
    except _TooDeep:
        return _rebuild(term, lambda var: _fresh(var, mapping))


def renamed_instance(term: Term_, mapping: dict[Var, Term_], bindings: Bindings) -> Term_:
    """``substitute(rename(term, mapping), bindings)`` in one pass.

    A clause's body goal is renamed only when it is proved, so one copy is
    built instead of two (a renamed goal, then its instance).  Variables new
    to ``mapping`` get fresh ones, recorded for the clause's later goals.
    """
    if type(term) is Term and term.ground:
        return term

    def instance(var: Var) -> Term_:
        new = mapping.get(var)
        if new is None:
            new = mapping[var] = Var(var.name)
            return new
        return substitute(new, bindings)

    return _map_variables(term, instance)


def unify_renamed(pattern: Term_, term: Term_, mapping: dict[Var, Term_],
                  bindings: Bindings) -> bool:
    """``unify(rename(pattern, mapping), term, bindings)``, renaming only what it must.

    A variable of ``pattern`` met first against a subterm of ``term`` stands
    for that subterm (``mapping`` records it, for renaming the rest of the
    clause), and a ground part of ``pattern`` is matched as it is: a clause
    head is copied only where it binds a variable of the goal.

    >>> X, Y = Var("X"), Var("Y")
    >>> mapping, b = {}, {}
    >>> unify_renamed(Term("f", (X, X)), Term("f", (Term("a"), Y)), mapping, b)
    True
    >>> str(substitute(mapping[X], b)), str(b[Y])
    ('a', 'a')
    """
    stack = [(pattern, term)]
    while stack:
        p, t = stack.pop()
        kind = type(p)
        if kind is Var:
            known = mapping.get(p)
            if known is None:
                mapping[p] = t
            elif not unify(known, t, bindings):
                return False
        elif kind is not Term or p.ground:
            if not unify(p, t, bindings):
                return False
        else:
            t = walk(t, bindings)
            if type(t) is Term:
                if (t.functor != p.functor or len(t.args) != len(p.args)
                        or t.quoted != p.quoted):
                    return False
                stack.extend(zip(p.args, t.args, strict=True))
            elif not unify(rename(p, mapping), t, bindings):
                return False
    return True


def _fresh(var: Var, mapping: dict[Var, Var]) -> Var:
    new = mapping.get(var)
    if new is None:
        new = mapping[var] = Var(var.name)
    return new


def _renamed(term: Term_, mapping: dict[Var, Var], depth: int) -> Term_:
    kind = type(term)
    if kind is Var:
        new = mapping.get(term)
        if new is None:
            new = mapping[term] = Var(term.name)
        return new
    if kind is not Term or term.ground:
        return term
    if depth > SHALLOW:
        raise _TooDeep
    args = []
    for arg in term.args:
        kind = type(arg)
        if kind is Var:
            new = mapping.get(arg)
            if new is None:
                new = mapping[arg] = Var(arg.name)
            args.append(new)
        elif kind is Term and not arg.ground:
            args.append(_renamed(arg, mapping, depth + 1))
        else:
            args.append(arg)
    return Term(term.functor, tuple(args), term.quoted, term.location)


def _rebuild(term: Term_, replace, expand_values: bool = False) -> Term_:
    """Rebuild ``term`` bottom-up, replacing each variable ``v`` by ``replace(v)``.

    ``replace`` returns a term, or None to keep the variable.  With
    ``expand_values`` the returned term is itself rebuilt (for triangular
    bindings).  Subterms that do not change are shared, not copied, and ground
    ones are not even walked: a call on a long ground list costs what its
    variables cost, so deterministic list recursion stays linear.
    """
    if type(term) is not Var and (type(term) is not Term or term.ground):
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
        elif type(t) is Term and not t.ground:
            stack.append((True, t))
            stack.extend((False, arg) for arg in reversed(t.args))
        else:  # a constant or a ground term: nothing to replace, shared as it is
            results.append(t)
    return results[0]


def variant_key(term: Term_) -> Term_:
    """A canonical form of ``term`` equal for all its variants (same up to renaming).

    Variables are replaced by ``'$VAR'(i)`` terms numbered in order of first
    occurrence, so the key is hashable and equal for ``f(X, Y, X)`` and
    ``f(A, B, A)``.
    """
    if type(term) is Term and term.ground:
        return term
    numbering: dict[Var, Term_] = {}

    def number(var: Var) -> Term_:
        key = numbering.get(var)
        if key is None:
            n = len(numbering)
            key = numbering[var] = _NUMBERED[n] if n < len(_NUMBERED) else _numbered(n)
        return key

    return _map_variables(term, number)


def _numbered(n: int) -> Term:
    return Term("$VAR", (Number(n),))


_NUMBERED = tuple(_numbered(n) for n in range(32))
"""The first ``'$VAR'(i)`` terms, made once (they are constants)."""
