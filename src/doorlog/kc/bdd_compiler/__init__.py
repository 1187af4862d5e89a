"""The BDD compiler: a formula as one shared BDD per root (see :mod:`.circuit`).

It builds on the standalone BDD package :mod:`doorlog.kc.bdd`; cyclic atom
sets are solved by elimination (:mod:`.fixpoint`), in the units of
:mod:`.units`, and the result converts to smooth d-DNNF (:mod:`.to_nnf`).
"""

from doorlog.kc.bdd_compiler.circuit import BDDCircuit
from doorlog.kc.bdd_compiler.to_nnf import bdd_to_nnf

__all__ = ["BDDCircuit", "bdd_to_nnf"]
