"""Independent, seeded jobs of the offline experiments, run on Dask distributed.

``rps-experiment``, ``rps-sweep`` and ``rps-calibrate`` hand their jobs (one simulated session
each) to :func:`run_jobs`.  It runs them on an embedded ``LocalCluster`` with ``workers``
single-threaded worker processes, or, with ``scheduler`` (``tcp://HOST:8786``), on a running
cluster (``dask scheduler`` / ``dask worker``, dask-jobqueue on SLURM, ...) whose workers have
this project installed.  One worker and no scheduler: the jobs run in this process, as there is
nothing to share out and a cluster would only add its start-up.

A job depends on its own seed only, so whichever worker runs it gives the same result.  With a
``results_dir``, each result is written atomically to ``<key>.pkl`` as soon as it arrives, and
``resume`` skips the keys already there whose job was the same (a file of a job with other
inputs, say another ``--minutes``, is run again).  A worker that dies mid-job is the scheduler's to
handle: it runs that job again elsewhere (``distributed.scheduler.allowed-failures`` times) and
the results already in keep arriving.
"""

from __future__ import annotations

import hashlib
import logging
import pickle
import sys
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from rps_common.files import atomic_write_bytes
from tqdm import tqdm

RESULT_SUFFIX = ".pkl"  # a job's result: pickled (fingerprint of the job, return value of its function)


def fingerprint(payload: Any) -> str:
    """A digest of a job's inputs (dataclass and dict reprs are stable)."""
    return hashlib.sha256(repr(payload).encode()).hexdigest()[:16]


def load_results(results_dir: Path | None, jobs: Mapping[str, Any]) -> dict[str, Any]:
    """The results of ``jobs`` already in ``results_dir``; a damaged file, or one of a job with
    other inputs, counts as not there (with a message)."""
    done: dict[str, Any] = {}
    if results_dir is None:
        return done
    for key, payload in jobs.items():
        path = results_dir / f"{key}{RESULT_SUFFIX}"
        try:
            saved_for, result = pickle.loads(path.read_bytes())
        except FileNotFoundError:
            continue
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError) as exc:
            print(f"[jobs] {path}: unreadable ({exc}); the job runs again", file=sys.stderr)
            continue
        if saved_for != fingerprint(payload):
            print(f"[jobs] {path}: from a job with other inputs; the job runs again", file=sys.stderr)
            continue
        done[key] = result
    return done


class JobRunner:
    """Where jobs run: in this process, an embedded LocalCluster, or a running scheduler.  A
    context manager, so that a study of many batches starts its cluster once."""

    def __init__(self, workers: int, scheduler: str | None = None) -> None:
        self.workers = max(1, int(workers))
        self.scheduler = scheduler
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> JobRunner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the client and the embedded cluster, if any."""
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def _dask_client(self, n_jobs: int) -> Any:
        from distributed import Client, LocalCluster

        if self._client is None:
            if self.scheduler is None:
                self._cluster = LocalCluster(n_workers=min(self.workers, n_jobs), threads_per_worker=1,
                                             processes=True, dashboard_address=None,
                                             silence_logs=logging.ERROR)  # fmt: skip
                self._client = Client(self._cluster)
            else:
                self._client = Client(self.scheduler, timeout="30s")
        return self._client

    def run(
        self,
        fn: Callable[[Any], Any],
        jobs: Mapping[str, Any],
        *,
        results_dir: Path | None = None,
        resume: bool = False,
        progress: bool = True,
        desc: str = "jobs",
    ) -> dict[str, Any]:
        """``{key: fn(payload)}`` for every job, in the order of ``jobs``."""
        keys = list(jobs)
        done = load_results(results_dir, jobs) if resume else {}
        todo = [k for k in keys if k not in done]
        if results_dir is not None:
            results_dir.mkdir(parents=True, exist_ok=True)
        bar = tqdm(total=len(keys), initial=len(done), unit="job", desc=desc, disable=not progress, file=sys.stderr)

        def finished(key: str, result: Any) -> None:
            if results_dir is not None:
                saved = (fingerprint(jobs[key]), result)
                atomic_write_bytes(results_dir / f"{key}{RESULT_SUFFIX}", pickle.dumps(saved, protocol=5))
            done[key] = result
            bar.update()

        try:
            if todo and self.scheduler is None and self._client is None and min(self.workers, len(todo)) <= 1:
                for key in todo:
                    finished(key, fn(jobs[key]))
            elif todo:
                from distributed import as_completed

                client = self._dask_client(len(todo))
                run = uuid.uuid4().hex[:8]  # keys unique to this call: a shared scheduler may hold others
                futures = {client.submit(fn, jobs[key], key=f"rps-{key}-{run}", pure=False): key for key in todo}
                for future in as_completed(futures):
                    finished(futures[future], future.result())
        finally:
            bar.close()
        return {k: done[k] for k in keys}


def run_jobs(
    fn: Callable[[Any], Any],
    jobs: Mapping[str, Any],
    *,
    workers: int,
    scheduler: str | None = None,
    results_dir: Path | None = None,
    resume: bool = False,
    progress: bool = True,
    desc: str = "jobs",
) -> dict[str, Any]:
    """One set of jobs on a :class:`JobRunner` of its own."""
    with JobRunner(workers, scheduler) as runner:
        return runner.run(fn, jobs, results_dir=results_dir, resume=resume, progress=progress, desc=desc)
