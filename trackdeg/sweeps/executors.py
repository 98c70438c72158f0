"""Executors of a sweep's chunks: in-process, or on a Dask cluster; and the progress bar.

Both executors take the same tasks (argument tuples of
:func:`trackdeg.sweeps.cases.evaluate_chunk`) and hand each
:class:`~trackdeg.sweeps.cases.ChunkResult` to the same callback, so the
plan, the store and the labels do not know which one ran.

The temporary local cluster
---------------------------
``client=None`` (large sweeps) or ``"local"`` starts a
:class:`distributed.LocalCluster` with one single-threaded worker process per
core. Its scheduler and workers listen on TCP ports of ``127.0.0.1`` **without
authentication**: on a shared machine another user can connect and run code
in the workers (as you). Pass ``security=True`` for a cluster whose
connections use TLS with a throw-away certificate
(:meth:`distributed.security.Security.temporary`, needs the ``cryptography``
package), or a :class:`distributed.security.Security` of your own.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import threading

from .cases import evaluate_chunk

MMAP_THRESHOLD = 32 * 2**20
"""glibc malloc: blocks above this are mapped afresh (32 MiB, the largest glibc accepts on 64 bit)."""
TRIM_THRESHOLD = 128 * 2**20
"""glibc malloc: free heap above this is returned to the system."""


def worker_environment():
    """Dask configuration for worker processes that suits the solver (a context manager).

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``: glibc
    then returns freed memory at once and maps the solver's MB-sized numpy
    temporaries afresh for every case (minor page faults). This keeps Dask's
    other defaults (``OMP_NUM_THREADS=1`` etc.) and sets
    ``MALLOC_MMAP_THRESHOLD_`` and ``MALLOC_TRIM_THRESHOLD_`` high, so those
    temporaries are reused from the heap. Use it around the creation of your
    own LocalCluster::

        with trackdeg.sweeps.worker_environment():
            cluster = LocalCluster(n_workers=2, threads_per_worker=1)
    """
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    env.update(MALLOC_MMAP_THRESHOLD_=str(MMAP_THRESHOLD), MALLOC_TRIM_THRESHOLD_=str(TRIM_THRESHOLD))
    return dask.config.set({"distributed.nanny.pre-spawn-environ": env})


def cluster_security(security):
    """``security`` as a :class:`distributed.security.Security` (or None): True for a temporary TLS one."""
    if security is None or security is False:
        return None
    from distributed.security import Security

    if security is True:
        try:
            return Security.temporary()
        except ImportError:
            raise ValueError("security=True (TLS) needs the 'cryptography' package: "
                             "pip install cryptography") from None
    if not isinstance(security, Security):
        raise ValueError(f"security must be None, True or a distributed.security.Security; got {security!r}")
    return security


def available_cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


@contextlib.contextmanager
def client_for(client, n_workers, n_chunks, security=None):
    """Yield a distributed Client for ``client``, or None to run in-process."""
    if client is not None and not isinstance(client, str):
        yield client  # a dask.distributed.Client given by the user
        return
    if client == "serial":
        yield None
        return
    from distributed import Client, LocalCluster

    sec = cluster_security(security)
    if isinstance(client, str) and client != "local":
        with Client(client, set_as_default=False, **({"security": sec} if sec else {})) as c:
            yield c
        return
    n = max(1, min(int(n_workers or available_cores()), n_chunks))
    if client is None and n == 1:
        yield None
        return
    kwargs = {"security": sec, "protocol": "tls"} if sec else {}
    with worker_environment(), _sigint_ignored():
        # ":0": any free port (None still binds 8787 and warns, on the page, when another cluster holds it)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.CRITICAL, **kwargs)
    with cluster, Client(cluster, set_as_default=False, **({"security": sec} if sec else {})) as c:
        yield c


@contextlib.contextmanager
def _sigint_ignored():
    """Start worker processes with SIGINT ignored: Ctrl-C stops the sweep in this process,
    which shuts the cluster down, instead of printing a traceback from every worker."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def run_serial(tasks, handle) -> None:
    """Evaluate the chunks one after the other in this process."""
    for args in tasks:
        handle(evaluate_chunk(*args))


def run_dask(client, tasks, handle) -> None:
    """Evaluate the chunks on ``client``'s workers, a bounded window of tasks in flight."""
    from distributed import as_completed

    tasks = iter(tasks)
    window = max(4, 2 * sum(client.nthreads().values()))
    seq = as_completed(loop=client.loop)
    futures = set()

    def submit():
        args = next(tasks, None)
        if args is not None:
            f = client.submit(evaluate_chunk, *args, pure=False)
            futures.add(f)
            seq.add(f)

    for _ in range(window):
        submit()
    try:
        for future in seq:
            result = future.result()   # re-raises a worker's exception here
            futures.discard(future)
            handle(result)
            submit()
    finally:
        if futures:
            client.cancel(list(futures))


# -------------------------------------------------------------------------- progress
def _in_notebook() -> bool:
    ip = sys.modules.get("IPython")
    try:
        shell = ip.get_ipython() if ip else None
    except Exception:
        return False
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


def progress_bar(enabled, total, initial):
    """A tqdm bar over cases, or None: auto (``None``) shows it in a terminal or a notebook."""
    if enabled is None:
        enabled = _in_notebook() or bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return None
    bar = None
    if _in_notebook():
        try:
            import ipywidgets  # noqa: F401
            from tqdm.notebook import tqdm as bar
        except ImportError:
            bar = None
    if bar is None:
        from tqdm.std import tqdm as bar
    kwargs = {} if bar.__module__.endswith("notebook") else {"file": sys.stderr, "dynamic_ncols": True}
    return bar(total=total, initial=initial, unit="case", desc="trackdeg sweep", **kwargs)
