"""Run many independent jobs in parallel, with joblib processes or a Dask cluster.

A job is a picklable top-level function applied to one keyword dictionary. Results
come back in the order of the jobs, whatever the backend and completion order, so the
same seeds give the same results on every backend.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any

from ltlaux.errors import ConfigError

BACKENDS = ("serial", "joblib", "dask")


def run_jobs(
    fn: Callable[..., Any],
    jobs: Sequence[dict[str, Any]],
    *,
    backend: str = "joblib",
    n_jobs: int = 2,
    address: str | None = None,
    progress: bool = True,
    desc: str = "runs",
    on_result: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """Apply ``fn(**job)`` to every job and return the results in job order.

    ``on_result(i, result)`` is called in this process as each job finishes (in the order
    they finish), e.g. to save it.

    ``backend`` is ``"serial"``, ``"joblib"`` (processes, ``n_jobs`` workers) or
    ``"dask"`` (``address`` of a scheduler, or a ``distributed.Client``-compatible
    string such as ``"tcp://127.0.0.1:8786"``). A progress bar goes to stderr.

    >>> run_jobs(pow, [{"base": 2, "exp": 3}, {"base": 3, "exp": 2}], backend="serial",
    ...          progress=False)
    [8, 9]
    """
    if backend not in BACKENDS:
        raise ConfigError(f"expected a backend in {BACKENDS}, got {backend!r}")
    if backend == "dask" and not address:
        raise ConfigError("expected a scheduler address with the dask backend, got none")
    from tqdm.auto import tqdm

    bar = tqdm(total=len(jobs), desc=desc, disable=not progress, file=sys.stderr, leave=False)
    results: list[Any] = [None] * len(jobs)
    try:
        if backend == "serial" or len(jobs) <= 1:
            for i, job in enumerate(jobs):
                results[i] = fn(**job)
                if on_result is not None:
                    on_result(i, results[i])
                bar.update(1)
        elif backend == "joblib":
            from joblib import Parallel, delayed

            indexed = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
                delayed(_indexed)(fn, i, job) for i, job in enumerate(jobs)
            )
            for i, value in indexed:
                results[i] = value
                if on_result is not None:
                    on_result(i, value)
                bar.update(1)
        else:
            from distributed import Client, as_completed

            with Client(address) as client:
                futures = [client.submit(_indexed, fn, i, job, pure=False) for i, job in enumerate(jobs)]
                for future in as_completed(futures):
                    i, value = future.result()
                    results[i] = value
                    if on_result is not None:
                        on_result(i, value)
                    bar.update(1)
    finally:
        bar.close()
    return results


def _indexed(fn: Callable[..., Any], i: int, job: dict[str, Any]) -> tuple[int, Any]:
    return i, fn(**job)


__all__ = ["BACKENDS", "run_jobs"]
