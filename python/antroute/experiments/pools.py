"""Where the runs of a sweep execute: a local process pool whose workers end when the sweep that
started them dies, or a Dask distributed cluster reached within a connect timeout. Either way
at most a window of tasks is in flight, so that a million runs cost no more memory than a few,
and results come back as they finish."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from itertools import islice
from typing import Any
from urllib.parse import urlsplit

from antroute.errors import ParameterError

#: Seconds to wait for a Dask scheduler to answer (connection and handshake) before giving up.
CONNECT_TIMEOUT_S = 10.0

#: Tasks in flight per local worker: enough that none waits for work, few enough that pending
#: tasks hold no memory to speak of.
TASKS_PER_WORKER = 4

#: Tasks in flight on a Dask cluster (the scheduler hands them to its workers).
CLUSTER_WINDOW = 1024

#: Linux's prctl(2) option that sends the caller a signal when its parent dies.
_PR_SET_PDEATHSIG = 1


class SchedulerError(ParameterError):
    """The parameter ``scheduler`` (the CLI's ``--scheduler``) names no Dask scheduler that can
    be used."""


def scheduler_address(address: str) -> str:
    """``address`` (``tcp://HOST:PORT``, ``tls://HOST:PORT`` or ``HOST:PORT``) as Dask takes it;
    refused with a message naming the parameter ``scheduler`` when it is not one.

    Examples
    --------
    >>> scheduler_address("127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    >>> try:
    ...     scheduler_address("127.0.0.1:notaport")
    ... except SchedulerError as e:
    ...     print(e)  # doctest: +NORMALIZE_WHITESPACE
    parameter `scheduler`: expected tcp://HOST:PORT with a port from 1 to 65535,
    got '127.0.0.1:notaport'
    """
    text = address.strip()
    parts = urlsplit(text if "://" in text else f"tcp://{text}")
    try:
        port = parts.port
    except ValueError:  # not a number, or out of range
        port = None
    if parts.scheme not in ("tcp", "tls") or not parts.hostname or port is None or port < 1:
        raise SchedulerError(
            "parameter `scheduler`: expected tcp://HOST:PORT with a port from 1 to 65535, "
            f"got {address!r}"
        )
    return f"{parts.scheme}://{parts.netloc}"


def _end_with_parent(parent: int) -> None:
    """Initializer of a local worker: the worker ends when ``parent`` (the sweep) dies, even by
    ``kill -9``, instead of running on as an orphan. Linux's kernel signals it at once
    (PR_SET_PDEATHSIG); elsewhere a thread watches the parent's pid."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    else:

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(0.5)
            os._exit(1)

        threading.Thread(target=watch, name="antroute-parent-watch", daemon=True).start()
    if os.getppid() != parent:  # it died before the signal was asked for
        os._exit(1)


def run_local(task: Callable[[Any], Any], items: Iterable[Any], workers: int) -> Iterator[Any]:
    """``task(item)`` for every item on ``workers`` processes, results in the order they finish;
    at most ``TASKS_PER_WORKER * workers`` tasks submitted at a time. The workers end with the
    calling process (:func:`_end_with_parent`). When the consumer stops early, tasks not started
    are cancelled and the running ones finish."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # spawn: the caller may have engine threads running, which a fork would copy half-way
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=ctx,
        initializer=_end_with_parent,
        initargs=(os.getpid(),),
    )
    try:
        it = iter(items)
        running = {pool.submit(task, item) for item in islice(it, TASKS_PER_WORKER * workers)}
        while running:
            done, running = wait(running, return_when=FIRST_COMPLETED)
            running |= {pool.submit(task, item) for item in islice(it, len(done))}
            for future in done:
                yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _answers(address: str) -> None:
    """Raises ``TimeoutError`` unless a Dask peer at ``address`` connects and says hello within
    :data:`CONNECT_TIMEOUT_S`: Dask's own connect timeout does not cover the hello, so that a
    peer that accepts and never answers would hold ``Client`` for as long as it likes. On a
    thread of its own, so that a caller's running event loop does not matter."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect

    async def hello() -> None:
        comm = await connect(address, timeout=CONNECT_TIMEOUT_S)
        await comm.close()

    with ThreadPoolExecutor(1, thread_name_prefix="antroute-scheduler") as probe:
        probe.submit(asyncio.run, asyncio.wait_for(hello(), CONNECT_TIMEOUT_S)).result()


def run_on_cluster(task: Callable[[Any], Any], items: Iterable[Any], address: str) -> Iterator[Any]:
    """``task(item)`` for every item on the Dask cluster at ``address``, results as they finish,
    at most :data:`CLUSTER_WINDOW` tasks submitted at a time. Refused in one line
    (:class:`SchedulerError`) when Dask's ``distributed`` is not installed or no scheduler
    answers within :data:`CONNECT_TIMEOUT_S`."""
    address = scheduler_address(address)
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise SchedulerError(
            "parameter `scheduler`: needs Dask's `distributed` package, which is not installed "
            "(pip install 'antroute[cluster]'), or leave parameter `scheduler` out to run on "
            "local processes"
        ) from None
    try:
        _answers(address)
        client = Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError):
        raise SchedulerError(
            f"parameter `scheduler`: no Dask scheduler answered at {address} within "
            f"{CONNECT_TIMEOUT_S:g} s; is it running?"
        ) from None
    with client:
        it = iter(items)
        futures = as_completed(
            [client.submit(task, i, pure=False) for i in islice(it, CLUSTER_WINDOW)]
        )
        for future in futures:
            result = future.result()
            future.release()
            for item in islice(it, 1):
                futures.add(client.submit(task, item, pure=False))
            yield result
