"""Traversals of complement-edge BDDs: reachability, restriction, Graphviz.

Like :mod:`doorlog.kc.bdd.wmc`, these functions read a manager's parallel
lists ``var``, ``lo``, ``hi`` (node id ``2 * index + complement``; index 0 is
the terminal) and walk explicit stacks, so depth is bounded only by memory.

>>> var, lo, hi = [1, 0], [0, 0], [0, 1]   # node 2 is the variable x0
>>> sorted(reachable(lo, hi, [2, 3]))
[0, 1]
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence


def reachable(lo: list[int], hi: list[int], roots: Iterable[int]) -> set[int]:
    """Regular indexes of all nodes below ``roots``, the terminal (0) included."""
    seen: set[int] = set()
    stack = [u >> 1 for u in roots]
    while stack:
        i = stack.pop()
        if i in seen:
            continue
        seen.add(i)
        if i:
            stack.append(lo[i] >> 1)
            stack.append(hi[i] >> 1)
    return seen


def restrict(
    var: list[int],
    lo: list[int],
    hi: list[int],
    mk: Callable[[int, int, int], int],
    u: int,
    values: Mapping[int, bool],
) -> int:
    """``u`` with the constants ``values[v]`` substituted for variables ``v``.

    Works on regular indexes (restricting ``NOT f`` is ``NOT`` restricting
    ``f``) in post-order; nodes below the deepest substituted level are kept.
    """
    if not values or u <= 1:
        return u
    deepest = max(values)
    done: dict[int, int] = {0: 0}  # regular index -> restricted signed node
    stack = [u >> 1]
    while stack:
        i = stack.pop()
        if i < 0:
            i = ~i
            v, low, high = var[i], lo[i], hi[i]
            if v in values:
                child = high if values[v] else low
                done[i] = done[child >> 1] ^ (child & 1)
            else:
                r_lo = done[low >> 1] ^ (low & 1)
                r_hi = done[high >> 1] ^ (high & 1)
                done[i] = mk(v, r_lo, r_hi)
            continue
        if i in done:
            continue
        v = var[i]
        if v > deepest:
            done[i] = i << 1
            continue
        stack.append(~i)
        if v in values:
            stack.append((hi[i] if values[v] else lo[i]) >> 1)
        else:
            stack.append(lo[i] >> 1)
            stack.append(hi[i] >> 1)
    return done[u >> 1] ^ (u & 1)


def _edge(src: str, dst: int, style: str) -> str:
    """One Graphviz edge into signed node ``dst`` (terminals drawn as 0 / 1)."""
    if dst <= 1:
        return f"  {src} -> t{dst} [style={style}];"
    attrs = f"style={style}"
    if dst & 1:
        attrs = "style=dotted, arrowhead=odot" if style == "solid" else attrs + ", arrowhead=odot"
    return f"  {src} -> n{dst >> 1} [{attrs}];"


def to_dot(
    var: list[int],
    lo: list[int],
    hi: list[int],
    var_names: Sequence[str],
    roots: Mapping[str, int] | Sequence[int],
    names: Sequence[str] | None = None,
) -> str:
    """Graphviz ``digraph`` text: one label per root, decision nodes by level.

    ``roots`` is a sequence (labelled ``r0, r1, ...``) or a mapping from label
    to node; ``names`` optionally overrides ``var_names`` per variable index.

    >>> print(to_dot([1, 0], [0, 0], [0, 1], ["x0"], {"not_a": 3}, ["a"]))
    digraph bdd {
      t0 [shape=box, label="0"];
      t1 [shape=box, label="1"];
      n1 [shape=circle, label="a"];
      n1 -> t0 [style=dashed];
      n1 -> t1 [style=solid];
      r0 [shape=plaintext, label="not_a"];
      r0 -> n1 [style=dotted, arrowhead=odot];
    }
    """
    if isinstance(roots, Mapping):
        labelled = [(str(label), u) for label, u in roots.items()]
    else:
        labelled = [(f"r{k}", u) for k, u in enumerate(roots)]
    labels = var_names if names is None else names
    lines = [
        "digraph bdd {",
        '  t0 [shape=box, label="0"];',
        '  t1 [shape=box, label="1"];',
    ]
    nodes = sorted(reachable(lo, hi, [u for _, u in labelled]) - {0}, key=lambda i: (var[i], i))
    for i in nodes:
        lines.append(f'  n{i} [shape=circle, label="{dot_escape(labels[var[i]])}"];')
        lines.append(_edge(f"n{i}", lo[i], "dashed"))
        lines.append(_edge(f"n{i}", hi[i], "solid"))
    for k, (label, u) in enumerate(labelled):
        lines.append(f'  r{k} [shape=plaintext, label="{dot_escape(label)}"];')
        lines.append(_edge(f"r{k}", u, "solid"))
    lines.append("}")
    return "\n".join(lines)


def dot_escape(text: str) -> str:
    """Escape a label for a double-quoted Graphviz string."""
    return str(text).replace("\\", "\\\\").replace('"', '\\"')


def compact(
    var: list[int], lo: list[int], hi: list[int], keep: Iterable[int]
) -> tuple[list[int], list[int], list[int], dict[int, int]]:
    """New ``(var, lo, hi, old index -> new index)`` holding only nodes below ``keep``.

    Children are always created before their parents, so keeping the survivors
    in index order keeps every child's index below its parent's.

    >>> compact([2, 0, 1], [0, 0, 0], [0, 1, 1], [4])   # only x1 survives
    ([2, 1], [0, 0], [0, 1], {0: 0, 2: 1})
    """
    order = sorted(reachable(lo, hi, keep))
    new_index = {old: new for new, old in enumerate(order)}
    new_var = [var[i] for i in order]
    new_lo = [(new_index[lo[i] >> 1] << 1) | (lo[i] & 1) for i in order]
    new_hi = [(new_index[hi[i] >> 1] << 1) | (hi[i] & 1) for i in order]
    return new_var, new_lo, new_hi, new_index
