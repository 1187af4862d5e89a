"""Knowledge compilation: a ``Formula`` (:mod:`.formula`) into a ``Circuit`` (:mod:`.circuit`).

Two compilers sit behind the circuit interface, the BDD compiler
(:mod:`.bdd_compiler`, on the standalone BDD package :mod:`.bdd`) and the
d-DNNF compiler (:mod:`.ddnnf`); both share the analysis of cyclic atom
definitions (:mod:`.analysis`), and every circuit converts to NNF
(:mod:`.nnf`), frozen into numpy arrays for batched evaluation (:mod:`.flat`).
This layer knows nothing of grounding: a formula is its only input.
"""
