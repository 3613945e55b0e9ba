"""run_batch: every runner of a manifest through Dask distributed, resumable, failures isolated.

By default a LocalCluster of processes with one thread each, and XLA held to one thread
per process (gaitfit.batch._worker.xla_environment), so N workers use N cores. With
`scheduler=ADDRESS` the same tasks go to an existing cluster (its workers must see the
files under the same paths). Runners whose inputs and settings hash to a finished result
in OUT are not fitted again.
"""
from __future__ import annotations

import logging
import os
import socket
from pathlib import Path

from gaitfit.batch._hash import input_hash
from gaitfit.batch._progress import Progress
from gaitfit.batch._results import USABLE_STATUSES, write_tables
from gaitfit.batch._worker import finished_row, fit_runner, xla_environment
from gaitfit.errors import InputError

POLL_S = 0.5


def default_workers() -> int:
    return max(1, min(os.cpu_count() or 1, 4))


def _pending(rows, out_dir):
    done, todo = {}, []
    for row in rows:
        try:
            digest = input_hash(row)
        except ValueError:
            todo.append(row)          # bad options: the worker reports them
            continue
        rec = finished_row(out_dir, row.name, digest)
        if rec is None:
            todo.append(row)
        else:
            done[row.name] = {**rec, "skipped": True}
    return done, todo


CONNECT_TIMEOUT_S = 5.0      # a scheduler that does not answer this fast is reported, not waited for


def check_scheduler(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """InputError naming --scheduler ADDRESS when nothing accepts a connection there (tcp://HOST:PORT
    or HOST:PORT; other protocols are left to Dask)."""
    proto, sep, rest = address.rpartition("://")
    if sep and proto not in ("tcp", "tls"):
        return
    host, _, port = rest.rpartition(":")
    where = f"--scheduler {address}"
    if not host or not port.isdigit():
        raise InputError(f"{where}: expected tcp://HOST:PORT (e.g. tcp://10.0.0.5:8786)")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise InputError(f"{where}: no Dask scheduler answers there ({exc.strerror or exc}); start one "
                         f"(`dask scheduler`) or leave out --scheduler for a local cluster") from None


def _client(scheduler, n_workers, threads):
    from dask.distributed import Client, LocalCluster
    if scheduler:
        check_scheduler(scheduler)
        try:
            return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S * 2:g}s"), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect a Dask client ({exc})") from None
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                           env=xla_environment(threads), silence_logs=logging.CRITICAL)
    return Client(cluster), cluster


def _outcome(fut):
    """The row a finished task returned, or None when the task itself failed."""
    try:
        return fut.result() if fut.status == "finished" else None
    except Exception:
        return None


def _collect(client, futures, progress, on_row):
    from dask.distributed import wait
    pending = set(futures)
    while pending:
        try:
            done, pending = wait(pending, timeout=POLL_S, return_when="FIRST_COMPLETED")
        except TimeoutError:
            done = set()
        for fut in done:
            on_row(_outcome(fut), fut)
        busy = sum(len(v) for v in client.processing().values())
        progress.running = min(busy, len(pending))
        progress.show()


def run_batch(rows, out_dir, *, scheduler: str | None = None, n_workers: int | None = None, threads: int = 1,
              cache: str | None = None, progress_stream=None) -> list[dict]:
    """Fit every row not already finished; returns all rows' results in manifest order and writes the tables."""
    out_dir = str(Path(out_dir).resolve())
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    results, todo = _pending(rows, out_dir)
    progress = Progress(len(rows), len(results), stream=progress_stream)
    progress.show()
    if todo:
        client, cluster = _client(scheduler, n_workers or default_workers(), threads)
        try:
            futures = {client.submit(fit_runner, row, out_dir, threads=threads, cache=cache, pure=False,
                                     key=f"gaitfit-fit-{row.name}-{os.urandom(4).hex()}"): row for row in todo}

            def on_row(rec, fut):
                row = futures[fut]
                if rec is None:                                 # the task itself died (e.g. a worker was lost)
                    rec = {"runner": row.name, "status": "error", "skipped": False, "n_trials": len(row.trials),
                           "message": f"the task ended with status {fut.status!r} (its worker may have died)"}
                results[row.name] = rec
                if rec["status"] in USABLE_STATUSES:
                    progress.done += 1
                else:
                    progress.failed += 1

            _collect(client, list(futures), progress, on_row)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    progress.running = 0
    progress.show(final=True)
    ordered = [results[r.name] for r in rows]
    write_tables(out_dir, ordered)
    return ordered
