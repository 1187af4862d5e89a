"""The E-step and batch queries on a Dask LocalCluster: the single-process answers.

One cluster of two worker processes serves the module (starting one costs
seconds); the CLI test and the fault test start their own.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest
from conftest import ROOT, shared_dir
from test_sources import ATOMS, MODEL, csv_text, evidence_text, rows

from doorlog import InconsistentEvidenceError, Program
from doorlog.batch import BatchQuery
from doorlog.cli import main
from doorlog.lfi import learn
from doorlog.lfi.sources import ColumnSource, EvidenceSource

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        yield client


def assert_same(result, expected):
    assert result.iterations == expected.iterations
    assert result.weights == pytest.approx(expected.weights, abs=1e-12, rel=0)
    assert result.log_likelihoods == pytest.approx(expected.log_likelihoods, abs=1e-9, rel=0)
    assert result.skipped == expected.skipped


def test_every_example_source_learns_the_same_on_the_cluster(client, tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    examples = rows()
    (tmp_path / "ex.ev").write_text(evidence_text(examples))
    (tmp_path / "ex.csv").write_text(csv_text(examples))
    pq.write_table(pa.table({a: [row.get(a) for row in examples] for a in ATOMS}),
                   tmp_path / "ex.parquet")
    expected = learn(Program.from_string(MODEL), examples, max_iter=30)
    sources = [examples, EvidenceSource(tmp_path / "ex.ev", 7),
               ColumnSource(tmp_path / "ex.csv", 7), ColumnSource(tmp_path / "ex.parquet", 7)]
    for source in sources:
        assert_same(learn(Program.from_string(MODEL), source, max_iter=30, client=client),
                    expected)


def test_shared_lfi_tasks_learn_the_same_on_the_cluster(client):
    folder = shared_dir("lfi")
    for name in ("alarm_partial", "action_ad_full"):
        model, examples = folder / f"{name}.pl", folder / f"{name}.ev"
        expected = learn(model, examples, max_iter=50, min_improvement=1e-9)
        assert_same(learn(model, EvidenceSource(examples), max_iter=50, min_improvement=1e-9,
                          client=client), expected)


def test_impossible_examples_are_reported_or_skipped_as_in_one_process(client):
    model = "t(0.5)::a. t(1.0)::b :- a."
    # after one M-step b is certain given a, so {a, not b} becomes impossible
    examples = [{"a": True, "b": True}] * 3 + [{"a": False}]
    with pytest.raises(InconsistentEvidenceError, match="impossible"):
        learn(Program.from_string(model), examples + [{"b": True, "a": False}], client=client,
              strict=True)
    expected = learn(Program.from_string(model), examples + [{"b": True, "a": False}])
    assert expected.skipped
    assert_same(learn(Program.from_string(model), examples + [{"b": True, "a": False}],
                      client=client), expected)


def test_an_iteration_sends_the_parameter_values_not_the_examples(client, monkeypatch):
    import doorlog.lfi.distributed as dist

    steps = []

    class Recorded(dist.DaskEStep):
        def __init__(self, *args):
            super().__init__(*args)
            steps.append(self)

    monkeypatch.setattr(dist, "DaskEStep", Recorded)
    coins = "t(_)::heads(C) :- coin(C).\n" + "".join(f"coin(c{i}).\n" for i in range(12))
    random = np.random.default_rng(1)
    for size in (10, 400):
        tosses = random.integers(0, 2, size=(size, 12))
        examples = [{f"heads(c{i})": bool(v) for i, v in enumerate(row)} for row in tosses]
        learn(Program.from_string(coins), examples, max_iter=2, client=client)
    small, large = steps
    assert 0 < small.bytes_sent == large.bytes_sent
    assert large.bytes_shipped > small.bytes_shipped  # the rows go once, with the circuit


def test_cli_learns_on_an_existing_cluster_given_its_scheduler(client, tmp_path, capsys):
    (tmp_path / "m.pl").write_text(MODEL)
    (tmp_path / "ex.ev").write_text(evidence_text(rows()))
    args = ["learn", str(tmp_path / "m.pl"), str(tmp_path / "ex.ev"), "-n", "20", "-q",
            "--json"]
    assert main(args) == 0
    expected = json.loads(capsys.readouterr().out)
    assert main(args + ["--scheduler", client.scheduler.address]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["iterations"] == expected["iterations"]
    assert got["weights"] == pytest.approx(expected["weights"], abs=1e-12, rel=0)


def test_batch_queries_over_a_bag_and_a_dataframe_are_the_in_memory_ones(client):
    dd = pytest.importorskip("dask.dataframe")
    import dask.bag
    import pandas

    from doorlog.lfi.distributed import dask_probabilities

    batch = BatchQuery(Program.from_string(MODEL.replace("t(0.3)", "0.3").replace(
        "t(0.4)", "0.4").replace("t(0.8)", "0.8").replace("t(0.6)", "0.6")),
        ["burglary", "earthquake"], ["alarm", "earthquake"])
    evidence = [{"alarm": a, "earthquake": e} for a in (True, False, None)
                for e in (True, False, None)] * 3
    expected = batch.probabilities(evidence)
    bag = dask.bag.from_sequence(evidence, npartitions=4)
    assert np.array(dask_probabilities(batch, bag).compute()) == pytest.approx(expected,
                                                                               abs=1e-15)
    frame = dd.from_pandas(pandas.DataFrame(evidence, dtype="boolean"), npartitions=3)
    got = dask_probabilities(batch, frame).compute()
    assert list(got.columns) == ["burglary", "earthquake"]
    assert got.to_numpy() == pytest.approx(expected, abs=1e-15)


def test_door_predictions_over_a_dask_dataframe_are_the_in_memory_ones(client):
    dd = pytest.importorskip("dask.dataframe")
    import pandas

    from doorlog.door.data import read_table
    from doorlog.door.distributed import dask_predict, dask_predict_proba
    from doorlog.door.model import DoorModel

    data = ROOT / "data" / "doors.csv"
    model = DoorModel("door").fit(read_table(data))
    frame = pandas.read_csv(data)
    doors = dd.from_pandas(frame, npartitions=3)
    assert (dask_predict(model, doors).compute().to_numpy() == model.predict(frame)).all()
    action, point = model.predict_proba(frame)
    got = dask_predict_proba(model, doors).compute().to_numpy()
    assert got == pytest.approx(np.hstack([action, point]), abs=1e-15)


def test_cli_workers_start_a_local_cluster_and_learn_the_same(tmp_path, capsys):
    (tmp_path / "m.pl").write_text(MODEL)
    (tmp_path / "ex.ev").write_text(evidence_text(rows()))
    args = ["learn", str(tmp_path / "m.pl"), str(tmp_path / "ex.ev"), "-n", "20", "-q",
            "--json"]
    assert main(args) == 0
    expected = json.loads(capsys.readouterr().out)
    assert main(args + ["--workers", "2"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["iterations"] == expected["iterations"]
    assert got["weights"] == pytest.approx(expected["weights"], abs=1e-12, rel=0)


def test_local_workers_get_malloc_thresholds_for_the_e_steps_arrays():
    from doorlog.lfi.distributed import MALLOC, cluster_client

    # Dask's default MALLOC_TRIM_THRESHOLD_ (64 kB) makes every temporary array of
    # the E-step a fresh mapping; a cluster started before (this module's) leaves
    # it in os.environ
    with distributed.LocalCluster(n_workers=1, dashboard_address=":0"):
        pass
    with cluster_client(workers=1) as client:
        found = client.run(lambda: {k: os.environ.get(k) for k in MALLOC})
    assert list(found.values()) == [{k: str(v) for k, v in MALLOC.items()}]


def test_a_worker_killed_during_an_e_step_changes_nothing(monkeypatch, tmp_path):
    import doorlog.lfi.distributed as dist

    examples = rows()
    expected = learn(Program.from_string(MODEL), examples, max_iter=12)
    marker = tmp_path / "started"

    def doomed(part, values):
        """The first part's task of the doomed E-step says which process runs it and
        waits to be killed; every other (and its rerun) just counts."""
        from doorlog.lfi import distributed

        try:
            with open(marker, "x") as handle:
                handle.write(str(os.getpid()))
        except FileExistsError:
            return distributed._part_counts(part, values)
        for _ in range(600):  # the test fails (nothing killed) rather than hang
            time.sleep(0.1)
        return distributed._part_counts(part, values)

    def doom_the_next_e_step(iteration, _):
        if iteration == 1:  # after the E-steps of iterations 0 and 1
            monkeypatch.setattr(dist, "_part_counts", doomed)

    killed = []

    def killer():
        while not marker.exists() or not marker.read_text():
            time.sleep(0.05)
        killed.append(int(marker.read_text()))
        os.kill(killed[0], signal.SIGKILL)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        workers = set(client.run(os.getpid).values())
        thread = threading.Thread(target=killer, daemon=True)
        thread.start()
        result = learn(Program.from_string(MODEL), examples, max_iter=12, client=client,
                       progress=doom_the_next_e_step)
        thread.join(timeout=1)
    assert len(killed) == 1 and killed[0] in workers  # a worker, mid-task
    assert_same(result, expected)
