"""``uavplan campaign run``: execute a campaign into a result store, resumably.

Runs go to local worker processes (one per core by default) or to a Dask cluster
(``dask.distributed``, the optional extra ``uavplan[dask]``). Each finished run is written to
the store in its own transaction as it arrives; finished runs are skipped on a re-run, so an
interrupted campaign resumes where it stopped, with nothing lost and nothing counted twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

from ..processes import dask_client
from ..formats import csv_text, parse_csv_bytes
from ..instance import Instance, Limits
from .campaign import CampaignSpec, RunKey
from .runner import Task, execute_parts, run_local, warm_up
from .store import Store

__all__ = ["CampaignOutcome", "run_campaign", "rebuild_instance", "DaskBackend"]


@dataclass(frozen=True)
class CampaignOutcome:
    """What a run of a campaign did: runs in the spec, skipped (finished before), done and
    failed now, and left to another runner working on the same folder at the same time."""

    total: int
    skipped: int
    done: int
    failed: int
    folder: Path
    first_error: str | None = None
    elsewhere: int = 0


def _header(instance: Instance) -> dict:
    from ..formats.results import instance_header

    return instance_header(instance)


def rebuild_instance(record: dict) -> Instance:
    """The instance of a stored campaign, from the field and header kept in the store."""
    from ..formats.results import with_header_models

    spec = record["spec"]
    header = spec["header"]
    limits = Limits(**header["limits"])
    instance = parse_csv_bytes(record["field_csv"].encode(), limits, record["instance"])
    return with_header_models(instance, header).with_options(name=record["instance"])


class DaskBackend:
    """A connection to a Dask cluster (``address`` of a scheduler, or ``local`` for a
    LocalCluster of one single-threaded worker process per core), made at once so that an
    unreachable scheduler is reported before anything is written."""

    def __init__(self, address: str) -> None:
        self.client, self.cluster = dask_client(address)

    def run(self, tasks: list[Task]) -> Iterator[tuple]:
        """Submit every task (each instance scattered once); yield outcomes as they finish."""
        from distributed import as_completed

        self.client.run(warm_up)
        instances = {}
        futures = []
        for task in tasks:
            identity = id(task.instance)
            if identity not in instances:
                instances[identity] = self.client.scatter(task.instance, broadcast=True)
            futures.append(self.client.submit(execute_parts, task.key, instances[identity], task.algorithm,
                                              task.config, task.seed, pure=False))
        for future in as_completed(futures):
            yield future.result()

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def run_campaign(spec: CampaignSpec, folder: str | Path, workers: int | None = None, dask: str | None = None,
                 on_start: Callable[[int, int], None] | None = None,
                 on_done: Callable[[bool], None] | None = None) -> CampaignOutcome:
    """Run every (instance, algorithm, seed) of ``spec`` not yet in the store at ``folder``.

    ``on_start(total, already_done)`` is called once the work is known; ``on_done(failed)``
    after each stored run.
    """
    folder = Path(folder)
    instances = {item.label: item.load() for item in spec.instances}  # input errors surface before any run
    seeds = spec.seed_values()
    backend = DaskBackend(dask) if dask else None
    try:
        return _run(spec, folder, instances, seeds, workers, backend, on_start, on_done)
    finally:
        if backend is not None:
            backend.close()


def _save_instances(store: Store, spec: CampaignSpec, instances: dict, digests: dict) -> None:
    """Store every instance of ``spec`` not stored yet under its label and digest, with its
    exact optimum (a changed instance is a new one: its old runs stay, never merged)."""
    from ..solvers.exact import solve_exact

    for item in spec.instances:
        if not store.has_instance(spec.name, item.label, digests[item.label]):
            instance = instances[item.label]
            reference = solve_exact(instance) if spec.exact_reference else None
            store.save_instance(spec.name, item.label, digests[item.label],
                                {**item.as_dict(), "header": _header(instance)}, csv_text(instance), reference)


def _pending(spec: CampaignSpec, instances: dict, digests: dict, seeds: list[int], finished: set) -> list[Task]:
    tasks = []
    for item in spec.instances:
        for algorithm in spec.algorithms:
            for index, seed in enumerate(seeds):
                key = RunKey(spec.name, item.label, digests[item.label], algorithm.label, algorithm.settings_hash,
                             index, seed)
                if (key.instance, key.digest, key.algorithm, key.settings_hash, key.seed_index, key.seed) in finished:
                    continue
                tasks.append(Task(key, instances[item.label], algorithm.name, algorithm.config(),
                                  None if algorithm.name == "exact" else seed))
    return tasks


def _run(spec, folder, instances, seeds, workers, backend, on_start, on_done) -> CampaignOutcome:
    from .store import instance_digest, owner_token

    digests = {label: instance_digest(instance) for label, instance in instances.items()}
    owner = owner_token()
    with Store(folder) as store:
        store.save_campaign(spec.name, {**spec.as_dict(), "digests": digests})
        _save_instances(store, spec, instances, digests)
        tasks = _pending(spec, instances, digests, seeds, store.finished_keys(spec.name))
        settings = {algorithm.label: algorithm.settings_json for algorithm in spec.algorithms}
        total = spec.total_runs
        skipped = total - len(tasks)
        if on_start:
            on_start(total, skipped)
        counts = {"done": 0, "failed": 0, "elsewhere": 0}
        first_error = None

        def claimed(candidates):
            # Claimed one at a time, as a worker is free: concurrent runners split the work.
            for task in candidates:
                if store.claim(task.key, owner):
                    yield task
                else:
                    counts["elsewhere"] += 1

        try:
            stream = (backend.run(list(claimed(tasks))) if backend is not None
                      else run_local(claimed(tasks), workers)) if tasks else ()
            for key, result, error in stream:
                store.record(key, settings[key.algorithm], result, error, owner)
                counts["failed" if error is not None else "done"] += 1
                first_error = first_error or error
                if on_done:
                    on_done(error is not None)
        finally:
            store.release(owner)
    return CampaignOutcome(total, skipped, counts["done"], counts["failed"], folder, first_error, counts["elsewhere"])
