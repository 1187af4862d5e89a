"""The d-DNNF compiler: a formula as CNF (:mod:`.cnf`), compiled top-down by
exhaustive DPLL with component caching (:mod:`.dpll`) into a smooth d-DNNF
per root (:mod:`.circuit`)."""

from doorlog.kc.ddnnf.circuit import DDNNFCircuit

__all__ = ["DDNNFCircuit"]
