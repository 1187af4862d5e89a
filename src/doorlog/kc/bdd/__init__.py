"""A standalone package of reduced ordered BDDs with complement edges.

It imports nothing outside itself (only the standard library), so it can be
published on its own, as the ``dd`` package is; doorlog's BDD compiler
(:mod:`doorlog.kc.bdd_compiler`) is one user of it.  The face is the
:class:`BDD` manager, whose operators take and return nodes (plain ints):

>>> from doorlog.kc.bdd import BDD
>>> bdd = BDD()
>>> rain, wind = bdd.var(bdd.add_var("rain")), bdd.var(bdd.add_var("wind"))
>>> storm = bdd.apply("and", rain, wind)
>>> bdd.wmc(storm, [(0.7, 0.3), (0.4, 0.6)])   # (weight false, weight true) per variable
0.18

Modules, each over the manager's parallel lists (``var``, ``lo``, ``hi``):

- :mod:`.manager`: the manager and its operators (the documented interface);
- :mod:`.apply`: the hot loops (AND, ITE, composition) and node construction;
- :mod:`.walk`: reachability, restriction, compaction, Graphviz;
- :mod:`.wmc`: weighted and exact model counts;
- :mod:`.segments`: segment-tree tiling of a range of levels.
"""

from .apply import NodeLimitExceeded
from .manager import BDD, DEFAULT_CACHE_LIMIT, FALSE, TRUE

__all__ = ["BDD", "DEFAULT_CACHE_LIMIT", "FALSE", "NodeLimitExceeded", "TRUE"]
