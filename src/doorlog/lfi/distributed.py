"""The E-step, and batch queries, on a Dask cluster (``pip install 'doorlog[distributed]'``).

The E-step is a sum over examples of per-example expected counts over
circuits that do not change, so it shards by rows: the client grounds and
compiles once (as in one process), splits each group's distinct rows into
parts, and ships each part once with its circuit's flat arrays
(:class:`~doorlog.kc.flat.FlatCircuit`; no compiler runs on a worker).  The
parts stay on the workers (held futures); an iteration sends only the
parameter values and gets back each part's expected counts and
log-likelihood, O(parameters) bytes, which the client adds up in part order
and hands to the M-step.  A part is submitted as a task, not scattered, so
the scheduler can rebuild it on another worker when its worker dies.

The counts are those of the single-process E-step summed in another order:
the learnt weights agree to rounding (~1e-15), not bit for bit.
"""

from __future__ import annotations

import copy
import os
import pickle
import uuid
from collections.abc import Hashable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np

from doorlog.batch import BatchQuery
from doorlog.errors import DoorlogError
from doorlog.kc.flat import FlatCircuit
from doorlog.lfi.examples import Skipped, impossible_example
from doorlog.lfi.groups import Counts, ExampleGroup
from doorlog.lfi.parameters import Disjunction

EXTRA = "pip install 'doorlog[distributed]'"


class MissingExtra(DoorlogError):
    """Dask is not installed."""


def distributed_module():
    """``dask.distributed``, or an error saying which extra to install."""
    try:
        import dask.distributed
    except ImportError:
        raise MissingExtra(f"Running on a Dask cluster needs Dask: {EXTRA}") from None
    return dask.distributed


@contextmanager
def cluster_client(scheduler: str | None = None, workers: int | None = None) -> Iterator:
    """A client of the cluster at ``scheduler``, or of a ``LocalCluster`` of
    ``workers`` single-threaded worker processes started and stopped here;
    None (one process) if neither is given.

    The local workers start with malloc settings of their own
    (:data:`MALLOC`), not Dask's default ``MALLOC_TRIM_THRESHOLD_`` of 64 kB:
    that turns off glibc's adaptive mmap threshold, so every temporary array
    of the E-step's passes (hundreds of kB to some MB each) was mapped and
    unmapped afresh, page faults and all, and a worker's E-step ran far
    slower than the same E-step in one process (see benchmarks/README.md).
    A cluster of one's own wants the same settings in its workers'
    environment."""
    if scheduler is None and workers is None:
        yield None
        return
    distributed = distributed_module()
    if scheduler is not None:
        with distributed.Client(scheduler) as client:
            yield client
        return
    with _environ({k: str(v) for k, v in MALLOC.items()}), \
            distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                     dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        yield client


MALLOC = {"MALLOC_MMAP_THRESHOLD_": 1 << 25, "MALLOC_TRIM_THRESHOLD_": 1 << 26}
"""glibc's malloc for the workers: arrays below 32 MB (the E-step's temporaries)
from the heap, and the heap's free top kept up to 64 MB, as glibc's adaptive
thresholds settle by themselves.  Set in ``os.environ`` while the cluster
runs, which the workers inherit: Dask's nanny lets the environment beat its
configuration, and a LocalCluster started earlier in this process leaves
Dask's value there."""


@contextmanager
def _environ(values: Mapping[str, str]) -> Iterator[None]:
    """``os.environ`` with ``values`` inside the block, as it was after it."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


@dataclass(frozen=True)
class _FlatOnly:
    """What a worker needs of a compiled circuit: its flat arrays."""

    flat: FlatCircuit


@dataclass
class _Part:
    group: ExampleGroup
    """Some rows of one group, with the group's circuit as flat arrays."""
    disjunctions: Mapping[Hashable, Disjunction]


@dataclass
class _PartResult:
    counts: Counts | None
    impossible: np.ndarray | None
    """The mask of rows impossible under the parameters sent (then no counts)."""
    reasons: list[tuple[str, str]]
    """(example, why) for each impossible example."""


def _keep(part: _Part) -> _Part:
    return part


def _part_counts(part: _Part, values: Mapping[Hashable, float]) -> _PartResult:
    """One part's expected counts under ``values`` (parameter index -> value)."""
    group = copy.copy(part.group)
    group.parameters = {i: replace(p, value=values[i]) for i, p in group.parameters.items()}
    counts = Counts()
    impossible = group.expectations(counts, part.disjunctions)
    if impossible is None:
        return _PartResult(counts, None, [])
    return _PartResult(None, impossible, group.impossible_reasons(impossible))


def _without(part: _Part, rows: np.ndarray) -> _Part:
    return _Part(part.group.without(rows), part.disjunctions)


class DaskEStep:
    """The learner's E-step over parts of the groups' rows held by a cluster's workers.

    Called as the single-process ``_expectations(groups, disjunctions, strict)``;
    the groups passed are ignored after construction (the workers hold them).
    """

    def __init__(self, client, groups: Sequence[ExampleGroup],
                 disjunctions: Mapping[Hashable, Disjunction], parts: int | None = None):
        self.client = client
        self._run = uuid.uuid4().hex
        self._parameters = groups[0].parameters if groups else {}
        workers = sorted(client.scheduler_info()["workers"])
        count = parts or max(1, len(workers))
        self._parts = []
        self.bytes_shipped = 0
        """The parts shipped to the workers (pickled), once, for the benchmarks."""
        for group in groups:
            for k, rows in enumerate(np.array_split(np.arange(len(group.rows)), count)):
                if len(rows):
                    part = _shippable(group, rows, disjunctions)
                    self.bytes_shipped += len(_pickled(part))
                    # spread over the workers, but any worker may rebuild a lost part
                    where = {"workers": [workers[k % len(workers)]]} if workers else {}
                    self._parts.append(self._submit(_keep, part, allow_other_workers=True,
                                                    **where))
        self.bytes_sent = 0
        """Parameter values sent so far (pickled), for the benchmarks."""
        self.bytes_received = 0
        """Expected counts received so far (pickled), for the benchmarks."""

    def _submit(self, function, *args, **options):
        key = f"doorlog-{function.__name__.strip('_')}-{self._run}-{uuid.uuid4().hex}"
        return self.client.submit(function, *args, key=key, pure=False, **options)

    def __call__(self, groups, disjunctions: Mapping[Hashable, Disjunction],
                 strict: bool) -> tuple[Counts, list[ExampleGroup], list[Skipped]]:
        skipped: list[Skipped] = []
        while True:
            values = {i: p.value for i, p in self._parameters.items()}
            self.bytes_sent += len(self._parts) * len(_pickled(values))
            results = self.client.gather([self._submit(_part_counts, part, values)
                                          for part in self._parts])
            self.bytes_received += sum(len(_pickled(r)) for r in results)
            found = next((i for i, r in enumerate(results) if r.impossible is not None), None)
            if found is None:
                return _total(results), groups, skipped
            skipped += [impossible_example(name, why, strict)
                        for name, why in results[found].reasons]
            impossible = results[found].impossible
            self._parts[found:found + 1] = [] if impossible.all() else [
                self._submit(_without, self._parts[found], impossible)]


def _shippable(group: ExampleGroup, rows: np.ndarray,
               disjunctions: Mapping[Hashable, Disjunction]) -> _Part:
    """The group's ``rows`` with its circuit reduced to the flat arrays."""
    mask = np.ones(len(group.rows), dtype=bool)
    mask[rows] = False
    part = group.without(mask)
    part.circuit = _FlatOnly(group.circuit.flat)
    return _Part(part, disjunctions)


def _total(results: list[_PartResult]) -> Counts:
    total = Counts()
    for result in results:
        total.log_likelihood += result.counts.log_likelihood
        for index, hits in result.counts.hits.items():
            total.add(index, hits, result.counts.support[index])
    return total


def _pickled(value) -> bytes:
    return pickle.dumps(value)


# --- batch queries over Dask collections ----------------------------------------------

def dask_probabilities(batch: BatchQuery, rows):
    """``batch.probabilities`` over a Dask bag of evidence rows (mappings from atom
    to bool/None), a bag of lists of probabilities; or over a Dask DataFrame (one
    column per observable atom, booleans, missing values unobserved: pandas'
    ``"boolean"`` dtype keeps both), a DataFrame with one column per query."""
    import dask.bag
    import dask.dataframe

    if isinstance(rows, dask.bag.Bag):
        return rows.map_partitions(_bag_probabilities, batch)
    if isinstance(rows, dask.dataframe.DataFrame):
        columns = [str(q) for q in batch.queries]
        meta = {c: "f8" for c in columns}
        return rows.map_partitions(_frame_probabilities, batch, columns, meta=meta)
    raise DoorlogError(f"Expected a Dask bag or DataFrame of evidence rows, not "
                       f"{type(rows).__name__}")


def _bag_probabilities(rows, batch: BatchQuery) -> list[list[float]]:
    rows = list(rows)
    return batch.probabilities(rows).tolist() if rows else []


def _frame_probabilities(frame, batch: BatchQuery, columns: list[str]):
    import pandas

    rows = [{atom: _truth(value) for atom, value in row.items()}
            for row in frame.to_dict("records")]
    values = batch.probabilities(rows) if rows else np.zeros((0, len(columns)))
    return pandas.DataFrame(values, columns=columns, index=frame.index)


def _truth(value) -> bool | None:
    """A DataFrame cell as evidence: a boolean, or missing (NA, None, NaN) for unobserved."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if value is None or value != value or str(value) == "<NA>":
        return None
    raise DoorlogError(f"An evidence value must be a boolean or missing, not {value!r}")
