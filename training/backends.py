"""Where `bench` jobs run: ``local`` (a pool of `workers` local processes, the default) or ``ray``
(one Ray task per job, on a local Ray or an existing cluster).

A job is a pair (function, args) of a module-level function that writes its result into its
run folder and returns a one-line message. Both backends make the same calls with the same
arguments, so the results (``eval.json``, run folders) are the same bit for bit: every job seeds
everything it draws from its arguments, and each uses one thread (``JOB_CPUS``; Ray sets
``OMP_NUM_THREADS`` from it). A job interrupted on either backend resumes from its run folder
when the bench is run again.

On a cluster (``--address``), pam-envs must be installed on every node and the results folder
must be on a file system all nodes share (the jobs write their run folders themselves).
"""

from __future__ import annotations

import importlib.util
import logging
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed

BACKENDS = ("local", "ray")
JOB_CPUS = 1  # CPUs declared per job (a training or an evaluation: one learner or one batch thread)
RAY_HINT = "ray is not installed; install the ray extra: pip install 'pam-envs[ray]'"

Job = tuple[Callable[..., str], tuple]


def check_backend(backend: str, address: str | None = None) -> None:
    """ValueError naming --backend / --address unless `backend` can run here."""
    if backend not in BACKENDS:
        raise ValueError(f"--backend: must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if address is not None and backend != "ray":
        raise ValueError(f"--address {address}: only with --backend ray")
    if backend == "ray" and importlib.util.find_spec("ray") is None:
        raise ValueError(f"--backend ray: {RAY_HINT}")


def run_jobs(
    todo: Sequence[Job],
    backend: str = "local",
    workers: int = 1,
    address: str | None = None,
    on_done: Callable[[str], None] | None = None,
) -> None:
    """Run every job of `todo` on `backend`; `on_done` gets each finished job's message. The first
    failing job's exception is raised once the running ones have ended (local) or been cancelled
    (ray); Ctrl-C stops every running job."""
    check_backend(backend, address)
    done = on_done or (lambda message: None)
    if backend == "ray":
        _run_ray(todo, workers, address, done)
    elif workers == 1:
        for fn, args in todo:
            done(fn(*args))
    else:
        _run_pool(todo, workers, done)


def _run_pool(todo: Sequence[Job], workers: int, done: Callable[[str], None]) -> None:
    from .evaluate import pool

    ex = pool(workers)
    try:
        for future in as_completed([ex.submit(fn, *args) for fn, args in todo]):
            done(future.result())
    except KeyboardInterrupt:  # stop the running jobs: their run folders resume where they were
        ex.shutdown(wait=False, cancel_futures=True)
        for child in multiprocessing.active_children():
            child.terminate()
        raise
    finally:  # a failed job: start nothing more, let the running ones end
        ex.shutdown(wait=True, cancel_futures=True)


def _call(fn: Callable[..., str], args: tuple) -> str:
    return fn(*args)


def _run_ray(todo: Sequence[Job], workers: int, address: str | None, done: Callable[[str], None]) -> None:
    """One Ray task per job (``num_cpus=JOB_CPUS``). Uses the Ray this process is connected to,
    else connects to `address`, else starts a local Ray of `workers` CPUs (shut down at the end)."""
    import ray

    started = not ray.is_initialized()
    if started:
        where = {"address": address} if address else {"num_cpus": workers}
        ray.init(**where, include_dashboard=False, logging_level=logging.ERROR, log_to_driver=False)
    task = ray.remote(_call).options(num_cpus=JOB_CPUS)
    pending = [task.remote(fn, args) for fn, args in todo]
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            try:
                done(ray.get(ready[0]))
            except ray.exceptions.RayTaskError as e:  # the job's own exception, not Ray's wrapper
                cause = getattr(e, "cause", None)
                if isinstance(cause, BaseException):
                    raise cause from None
                raise
    except BaseException:  # a failed job or Ctrl-C: stop the others (their folders resume)
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
