"""Executors for batch work: in-process, a local process pool, or a Dask cluster."""

from __future__ import annotations

from contextlib import contextmanager

import click

executor_options = [
    click.option("-j", "--jobs", type=click.IntRange(min=1), default=1, show_default=True,
                 help="Local worker processes."),
    click.option("--scheduler", default=None, metavar="ADDRESS",
                 help="Send the work to an existing Dask cluster (tcp://host:port)."),
    click.option("--dask-local", type=click.IntRange(min=1), default=None, metavar="N",
                 help="Start a local Dask cluster of N workers for the run."),
]


def with_executor_options(fn):
    for option in reversed(executor_options):
        fn = option(fn)
    return fn


@contextmanager
def executor_for(jobs: int, scheduler: str | None, dask_local: int | None):
    """The executor the options ask for (None: run in this process)."""
    from ._common import BadInput

    if scheduler and dask_local:
        raise BadInput("--scheduler and --dask-local exclude each other")
    if scheduler or dask_local:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise BadInput("Dask is not installed; pip install 'curvedfold[dask]'") from None
        if scheduler:
            try:
                client = Client(scheduler, timeout=10)
            except OSError as err:
                raise BadInput(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
            with client:
                yield client
        else:
            with LocalCluster(n_workers=dask_local, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                yield client
    elif jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=jobs) as pool:
            yield pool
    else:
        yield None
