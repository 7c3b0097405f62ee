"""Running a sweep: ``run_point`` in worker processes, results streamed to the journal and HDF5.

* :func:`run_point` is the one top-level, importable function the workers run. It limits BLAS /
  OpenMP threads to 1 in its process (threadpoolctl, once), runs the point's kind and never
  raises: an exception becomes a ``failed`` record with its message. FFT plans are built inside
  the worker (``numerics.fft``'s per-process cache), with the scene's ``numerics.fft_threads``
  (default 1), never pickled: a point is a small dict.
* :func:`execute` runs points with joblib: ``return_as="generator_unordered"``, ``batch_size=1``,
  on the loky backend (``workers`` processes, ``inner_max_num_threads=1``) or joblib's dask
  backend (an existing scheduler, or a LocalCluster on 127.0.0.1). A worker that dies costs only
  the points in flight on the pool at that moment (dispatched, not returned); the sweep goes on
  on a fresh pool and afterwards retries each of those points once, alone, so that a point that
  kills its worker cannot take another point down with it; dying a second time records the
  point as ``failed``.
* :func:`run_sweep` is the whole command: output checks, lock, journal (new, ``--resume`` or
  ``--force``), execution, periodic HDF5 checkpoints and the final file.

What can fail after the compute is checked before it: the output's names (the temporary name
of the HDF5 writes included) are created and removed in the output directory, the whole HDF5
file is written once to its temporary name (every string and attribute of the real file) and
removed, and ``--out`` may not be an input. A checkpoint that cannot be written is a note (the
journal holds every point); a final write that fails keeps the journal and says how to write
the file elsewhere (``--resume --journal OLD.journal --out NEW.h5``).

Bounded resources: loky runs at most as many workers as there are usable cores; every loky
worker watches its parent and exits when the parent is gone (even after a SIGKILL), so no
worker outlives its sweep. A dask scheduler is checked (address format, a connection and an
``identity`` answer within ``--scheduler-timeout``, at least one worker) before any work.

joblib runs ``n_jobs=1`` in the calling process, so one task in flight (``--workers 1``, the
isolated retries) runs on one loky worker process through joblib's executor (``_OneWorker``): a
crash of a point never takes the journal writer down.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import threading
import time
import traceback
import warnings
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import softdrop_cli
from softdrop_cli.io.paths import OutputPathError, check_output_path, temp_prefix
from softdrop_cli.io.sweep_file import ResultTable, write_sweep_file
from softdrop_cli.numerics.memory import SOLVES_ENV
from softdrop_cli.sweep.grid import SweepGrid
from softdrop_cli.sweep.journal import (
    Journal,
    JournalError,
    Lock,
    LockError,
    journal_path,
    lock_path,
    read_journal,
)
from softdrop_cli.sweep.kinds import STATUS_CODE, STATUSES, Kind, get_kind

TEMP_SUFFIX = ".tmp"
TEMP_RANDOM_CHARS = 8  # tempfile.mkstemp's random part

__all__ = [
    "THREAD_ENV_VARS",
    "run_point",
    "normalize_result",
    "SweepInputError",
    "SweepError",
    "SweepReport",
    "execute",
    "run_sweep",
    "BACKENDS",
    "usable_cores",
    "check_scheduler_address",
    "check_static_cache",
]

BACKENDS = ("loky", "dask")
SCHEDULER_TIMEOUT = 10.0  # seconds: connecting to --scheduler ADDRESS (--scheduler-timeout)
WATCHDOG_INTERVAL_S = 0.25  # a loky worker checks this often that its parent is alive
THREAD_ENV_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                   "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
FAILURE_STATUSES = frozenset(s.name for s in STATUSES if s.failure)


class SweepInputError(Exception):
    """Refused before any work (bad output path, lock held, journal mismatch, bad backend)."""


class SweepError(Exception):
    """The sweep could not go on (the execution backend itself failed)."""


class SweepWriteError(SweepError):
    """The final HDF5 file could not be written; every computed point is in the journal."""


# --------------------------------------------------------------------------------------------
# worker side
# --------------------------------------------------------------------------------------------

_thread_limits: Any = None


def _limit_threads() -> None:
    """One BLAS / OpenMP thread in this worker (once per process)."""
    global _thread_limits
    if _thread_limits is not None:
        return
    for var in THREAD_ENV_VARS:
        os.environ[var] = "1"  # libraries loaded from now on, and any child process
    try:
        from threadpoolctl import threadpool_limits

        _thread_limits = threadpool_limits(limits=1)  # libraries already loaded
    except Exception:  # noqa: BLE001 - thread limits are a performance matter only
        _thread_limits = False


def _watch_parent(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(0)  # the sweep is gone (even SIGKILLed): so is this worker
        time.sleep(WATCHDOG_INTERVAL_S)


def _worker_init(parent_pid: int, solves: int = 1) -> None:
    """loky worker initializer: one BLAS thread, the number of solves that run at once on this
    machine (``solves``: each solve's memory check takes its share of the available memory,
    ``numerics.memory``), and a watchdog that ends the worker when its parent (the sweep
    process) dies. The parent pid is compared, not pid 1: an orphan is re-parented to init or
    to a subreaper."""
    _limit_threads()
    os.environ[SOLVES_ENV] = str(solves)
    if os.getppid() != parent_pid:
        os._exit(0)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="softdrop-parent-watchdog",
                     daemon=True).start()


def usable_cores() -> int:
    """CPUs this process may use (affinity and cgroup quota, as loky counts them)."""
    try:
        from joblib import cpu_count

        return max(1, int(cpu_count()))
    except Exception:  # noqa: BLE001
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except (AttributeError, OSError):
            return max(1, os.cpu_count() or 1)


_ADDRESS = re.compile(r"^(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+)"
                      r":(?P<port>[0-9]{1,5})$")
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler_address(address: str) -> str:
    """The address if it looks like a dask scheduler's (``tcp://HOST:PORT``); else
    ``SweepInputError`` naming it (no connection is tried)."""
    m = _ADDRESS.match(address.strip()) if isinstance(address, str) else None
    why = None
    if m is None:
        why = "not a dask scheduler address: expected SCHEME://HOST:PORT, e.g. tcp://127.0.0.1:8786"
    elif m.group("scheme") not in (None, *_SCHEMES):
        why = f"unknown scheme {m.group('scheme')!r}: one of {', '.join(_SCHEMES)}"
    elif not 1 <= int(m.group("port")) <= 65535:
        why = f"port {m.group('port')} is out of range: must be in [1, 65535]"
    if why:
        raise SweepInputError(f"--scheduler {address!r}: {why}")
    return address.strip()


def _probe_scheduler(address: str, timeout: float) -> str | None:
    """Connect to ``address`` and ask for its identity, all within ``timeout`` seconds (in a
    daemon thread with its own event loop, so nothing can hang the sweep). Returns None if a
    dask scheduler answered, else why not."""
    import asyncio
    import socket

    m = _ADDRESS.match(address)
    if m is not None and m.group("scheme") in (None, "tcp", "tls"):
        # a plain TCP connection first: a closed port or an unknown host fails at once
        host = m.group("host").strip("[]")
        try:
            socket.create_connection((host, int(m.group("port"))), timeout=timeout).close()
        except socket.gaierror as exc:
            return f"unknown host {host!r} ({exc.strerror or exc})"
        except ConnectionRefusedError:
            return "connection refused (nothing listens there)"
        except (TimeoutError, socket.timeout):
            return f"no TCP connection within {timeout:g} s"
        except OSError as exc:
            return f"{exc.strerror or exc}"

    result: dict[str, Any] = {}

    async def ask() -> Any:
        from distributed.comm import connect

        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def target() -> None:
        try:
            result["reply"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as exc:  # noqa: BLE001 - reported as the reason
            result["error"] = exc

    thread = threading.Thread(target=target, name="softdrop-scheduler-probe", daemon=True)
    thread.start()
    thread.join(timeout + 2.0)
    if thread.is_alive():
        return f"no answer within {timeout:g} s"
    if "error" in result:
        exc = result["error"]
        if isinstance(exc, (TimeoutError, asyncio.TimeoutError)):
            return f"no answer within {timeout:g} s (is it a dask scheduler?)"
        text = " ".join(str(exc).split())[:200]
        return f"{type(exc).__name__}{': ' + text if text else ''}"
    reply = result.get("reply")
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        return f"the listener answered, but not as a dask scheduler ({str(reply)[:100]!r})"
    return None


def _describe_exception(exc: BaseException) -> str:
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        last = frames[-1]
        text += f" (at {Path(last.filename).name}:{last.lineno} in {last.name})"
    return text


def run_point(params: dict[str, Any]) -> dict[str, Any]:
    """Compute one grid point; never raises. Returns the kind's result dict plus
    ``index``, ``hash``, ``wall_time_s`` and ``pid``."""
    _limit_threads()
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:  # into the message, not on stderr
        warnings.simplefilter("always")
        try:
            out = dict(get_kind(params["kind"]).run(params))
        except Exception as exc:  # noqa: BLE001 - a failing point is recorded, the sweep goes on
            out = {"status": "failed", "message": _describe_exception(exc)}
    # the warnings the API collected into the record, and any raised outside it
    seen = [str(w) for w in out.pop("warnings", None) or []]
    seen += [f"{w.category.__name__}: {' '.join(str(w.message).split())}" for w in caught]
    if seen:
        kinds_seen = list(dict.fromkeys(seen))
        note = "numerical warnings: " + "; ".join(kinds_seen[:3]) + (
            f"; ... ({len(kinds_seen)} kinds)" if len(kinds_seen) > 3 else "")
        msg = str(out.get("message", ""))
        out["message"] = f"{msg}; {note}" if msg else note
    out["wall_time_s"] = time.perf_counter() - t0
    out["index"] = params["index"]
    out["hash"] = params["hash"]
    out["pid"] = os.getpid()
    return out


def normalize_result(raw: Any, kind: Kind, index: int, point_hash: str,
                     attempt: int = 1) -> dict[str, Any]:
    """A worker's result as a journal record: every field a float, a known status."""
    nan = float("nan")
    if not isinstance(raw, dict):
        raw = {"status": "failed", "message": f"worker returned {type(raw).__name__}, not a dict"}
    status = raw.get("status", "failed")
    message = str(raw.get("message", ""))
    if status not in STATUS_CODE or status == "pending":
        message = f"solver status {status!r} is not in the sweep status table: {message}"
        status = "failed"

    def num(x: Any) -> float:
        try:
            return float(x)
        except (TypeError, ValueError):
            return nan

    errors = raw.get("error_estimate") or {}
    values = {f.name: num(raw.get(f.name, nan)) for f in kind.fields}
    if status == "ok":
        bad = [name for name in kind.finite_when_ok if not math.isfinite(values.get(name, nan))]
        if bad:
            message = (f"the solver returned status 'ok' with non-finite {', '.join(bad)}; "
                       f"recorded as failed: {message}")
            status = "failed"
    if not isinstance(errors, dict):
        errors = {}
    record = {
        "type": "point",
        "index": int(index),
        "hash": point_hash,
        "status": status,
        "message": message,
        "values": values,
        "error_estimate": {f.name: num(errors.get(f.name, nan)) for f in kind.fields if f.has_error},
        "wall_time_s": num(raw.get("wall_time_s", nan)),
        "pid": raw.get("pid"),
        "attempt": attempt,
    }
    return record


def record_problem(rec: Any, kind: Kind) -> str | None:
    """Why a journal point record cannot be taken as a result, or None. Checks the shape a
    record written by this module has, and that status ok has finite values where the kind
    promises them (``Kind.finite_when_ok``)."""
    if not isinstance(rec, dict):
        return "is not a JSON object"
    if not isinstance(rec.get("index"), int) or isinstance(rec.get("index"), bool):
        return "has no integer 'index'"
    if not isinstance(rec.get("hash"), str):
        return "has no 'hash'"
    status = rec.get("status")
    if status not in STATUS_CODE or status == "pending":
        return f"has an unknown status {status!r}"
    for key, typ in (("values", dict), ("error_estimate", dict), ("message", str)):
        if not isinstance(rec.get(key), typ):
            return f"has no '{key}'" if key not in rec else f"has a malformed '{key}'"
    if not _is_number(rec.get("wall_time_s")):
        return "has a malformed 'wall_time_s'"
    values, errors = rec["values"], rec["error_estimate"]
    for f in kind.fields:
        if not _is_number(values.get(f.name)):
            return f"has no number for '{f.name}' in 'values'"
        if f.has_error and not _is_number(errors.get(f.name, math.nan)):
            return f"has a malformed error estimate for '{f.name}'"
    if status == "ok":
        bad = [n for n in kind.finite_when_ok if not math.isfinite(values[n])]
        if bad:
            return f"has status ok with NaN or inf in {', '.join(bad)}"
    return None


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


# --------------------------------------------------------------------------------------------
# execution
# --------------------------------------------------------------------------------------------


def _is_worker_death(exc: BaseException) -> bool:
    names = {c.__name__ for c in type(exc).__mro__}
    return bool(names & {"TerminatedWorkerError", "BrokenProcessPool", "KilledWorker",
                         "CommClosedError"})


def _lost_message(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if _is_worker_death(exc):
        codes = re.search(r"exit codes? of the workers? (?:are|is) \{([^}]*)\}", text)
        why = f"exit code {codes.group(1)}" if codes else text[:200]
        return (f"its worker process died twice while computing this point "
                f"({type(exc).__name__}: {why})")
    return f"the task failed twice outside the solver ({type(exc).__name__}: {text[:300]})"



class _Feed:
    """The task iterator handed to joblib; remembers which points joblib has taken."""

    def __init__(self, indices: list[int], make_point: Callable[[int], dict], fn: Callable):
        self._indices = indices
        self._make_point = make_point
        self._fn = fn
        self.taken: list[int] = []
        self._lock = threading.Lock()

    def __iter__(self) -> Iterator[Any]:
        from joblib import delayed

        for i in self._indices:
            point = self._make_point(i)
            with self._lock:
                self.taken.append(i)
            yield delayed(self._fn)(point)

    def taken_list(self) -> list[int]:
        with self._lock:
            return list(self.taken)


def _warm_up() -> None:
    """The first task of a worker started ahead (``_prestart_one_worker``): the solver's
    imports, so that the first point does not wait for them."""
    import softdrop_cli.physics.dynamics  # noqa: F401, PLC0415
    import softdrop_cli.physics.statics  # noqa: F401, PLC0415


def _prestart_one_worker() -> None:
    """Start the one loky worker of a one-worker sweep now, importing the solver, while this
    process reads the journal and writes the first file: the worker is the one ``_OneWorker``
    uses (joblib's reusable executor, the same arguments).  Measured on a 7-point uniform
    sweep, together with the lazy ``scipy.fft`` of ``numerics.fft``: 2.84 s -> 2.64 s (medians
    of five interleaved runs; ~0.1 s of it faster bases)."""
    try:
        _one_worker_executor(os.getpid()).submit(_warm_up)
    except Exception:  # noqa: BLE001  (the sweep itself reports a broken pool)
        pass


def _one_worker_executor(parent_pid: int):
    """joblib's access to loky's one reusable executor with one worker (``_worker_init``: one
    BLAS thread, one solve, the parent watchdog); the same arguments give the same executor,
    so a worker started ahead is the one the sweep uses (the Parallel calls of wider sweeps
    in the same process share it; loky's bare one lacks what joblib adds)."""
    from joblib.executor import get_memmapping_executor  # noqa: PLC0415

    return get_memmapping_executor(1, initializer=_worker_init, initargs=(parent_pid, 1))


class _OneWorker:
    """What ``Parallel(...)(feed)`` gives, for one task at a time on one loky worker process
    (``_worker_init``: one BLAS thread, one solve, the parent watchdog): a generator of the
    results; a dead worker raises from it (``TerminatedWorkerError``), and the next call gets a
    fresh process (loky's reusable executor)."""

    def __init__(self, parent_pid: int):
        self._parent_pid = parent_pid

    def __call__(self, feed):
        executor = _one_worker_executor(self._parent_pid)
        for fn, args, kwargs in feed:
            yield executor.submit(fn, *args, **kwargs).result()


@dataclass
class _Backend:
    name: str
    workers: int
    scheduler: str | None = None
    client: Any = None
    cluster: Any = None

    def description(self) -> str:
        if self.name == "loky":
            return f"{self.workers} loky worker process" + ("es" if self.workers != 1 else "")
        where = self.scheduler or f"a LocalCluster on 127.0.0.1 ({self.workers} workers)"
        return f"dask ({where}, {self.threads()} worker threads)"

    def threads(self) -> int:
        if self.client is None:
            return self.workers
        try:
            return int(sum(self.client.ncores().values()))
        except Exception:  # noqa: BLE001
            return self.workers

    def parallel(self, concurrent: int | None):
        """A joblib Parallel; ``concurrent=1`` keeps one task in flight (isolated retries)."""
        from joblib import Parallel, parallel_config

        if self.name == "loky":
            if concurrent == 1 or self.workers == 1:
                # one task in flight: one worker process (joblib's Parallel would run n_jobs=1
                # in this process, and n_jobs=2 started a second worker that imported the whole
                # solver for the tasks it took in turn: ~1 s of CPU a sweep)
                return contextlib.nullcontext(), _OneWorker(os.getpid())
            n_jobs = max(2, self.workers)
            pre = "2*n_jobs"
            solves = n_jobs
            cfg = parallel_config(backend="loky", inner_max_num_threads=1,
                                  initializer=_worker_init, initargs=(os.getpid(), solves))
        else:
            n_jobs = max(2, self.threads())
            local_single = self.cluster is not None and self.workers == 1
            pre = 1 if (concurrent == 1 or local_single) else "2*n_jobs"
            cfg = parallel_config(backend="dask", client=self.client)
        par = Parallel(n_jobs=n_jobs, return_as="generator_unordered", batch_size=1,
                       pre_dispatch=pre)
        return cfg, par

    def close(self) -> None:
        if self.client is not None:
            try:
                self.client.close()
            except Exception:  # noqa: BLE001
                pass
        if self.cluster is not None:
            try:
                self.cluster.close()
            except Exception:  # noqa: BLE001
                pass


def open_backend(name: str, workers: int, scheduler: str | None,
                 scheduler_timeout: float | None = None) -> _Backend:
    """Set up the execution backend. Raises ``SweepInputError`` for what the user can fix."""
    timeout = float(SCHEDULER_TIMEOUT if scheduler_timeout is None else scheduler_timeout)
    if name not in BACKENDS:
        raise SweepInputError(f"--backend {name}: must be one of {', '.join(BACKENDS)}")
    if workers < 1:
        raise SweepInputError(f"--workers {workers}: must be >= 1")
    if name == "loky":
        if scheduler is not None:
            raise SweepInputError("--scheduler needs --backend dask")
        return _Backend("loky", workers)
    try:
        import logging

        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise SweepInputError(f"--backend dask needs dask.distributed ({exc}); install it with "
                              "pip install 'softdrop[dask]'") from None
    if scheduler is not None:
        address = check_scheduler_address(scheduler)
        if not (timeout > 0 and math.isfinite(timeout)):
            raise SweepInputError(f"--scheduler-timeout {timeout:g}: must be > 0 (seconds)")
        where = f"--scheduler {address}: cannot connect to the dask scheduler at {address}"
        with _quiet_dask_logs():
            problem = _probe_scheduler(address, timeout)
            if problem:
                raise SweepInputError(f"{where}: {problem} (--scheduler-timeout {timeout:g} s)")
            try:
                client = Client(address, timeout=timeout, set_as_default=False)
            except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ...
                raise SweepInputError(f"{where}: {type(exc).__name__}: "
                                      f"{' '.join(str(exc).split())[:200]}") from None
            try:
                client.wait_for_workers(1, timeout=timeout)
            except Exception:  # noqa: BLE001 - TimeoutError
                _close_quietly(client)
                raise SweepInputError(f"--scheduler {address}: the dask scheduler at {address} "
                                      f"has no workers (waited {timeout:g} s, "
                                      "--scheduler-timeout)") from None
        return _Backend("dask", workers, address, client)
    # loopback only: the scheduler, the workers and their nannies listen on 127.0.0.1
    # (joblib computes in the calling process when the cluster has a single thread, so one
    # worker is run as two with one task in flight, as for loky)
    cluster = LocalCluster(n_workers=max(2, workers), threads_per_worker=1, processes=True,
                           host="127.0.0.1", scheduler_port=0, dashboard_address=None,
                           silence_logs=logging.ERROR,
                           env={SOLVES_ENV: str(max(2, workers) if workers > 1 else 1)})
    client = Client(cluster, set_as_default=False)
    return _Backend("dask", workers, None, client, cluster)


class _quiet_dask_logs:
    """distributed logs connection failures at WARNING/ERROR; the sweep reports them itself."""

    def __enter__(self) -> "_quiet_dask_logs":
        import logging

        self._logger = logging.getLogger("distributed")
        self._level = self._logger.level
        self._logger.setLevel(logging.CRITICAL)
        return self

    def __exit__(self, *exc: Any) -> None:
        self._logger.setLevel(self._level)


def _close_quietly(client: Any) -> None:
    try:
        client.close(timeout=2)
    except Exception:  # noqa: BLE001
        pass


def execute(indices: Iterable[int], make_point: Callable[[int], dict[str, Any]], *,
            backend: _Backend, on_result: Callable[[dict[str, Any], int], bool],
            on_event: Callable[[str], None] = lambda msg: None,
            point_fn: Callable[[dict[str, Any]], dict[str, Any]] = run_point) -> bool:
    """Run the points; ``on_result(raw_result, attempt)`` returns True to stop (fail-fast).

    Returns True if stopped by ``on_result``. A point whose worker died twice is reported to
    ``on_result`` as a ``failed`` result.
    """
    pending = list(indices)
    suspects: list[int] = []

    def run_round(todo: list[int], concurrent: int | None, attempt: int
                  ) -> tuple[bool, list[int], BaseException | None, list[int]]:
        """One Parallel call. Returns (stopped, lost in flight, error, not taken)."""
        feed = _Feed(todo, make_point, point_fn)
        returned: set[int] = set()
        cfg, par = backend.parallel(concurrent)
        gen = None
        with cfg:
            try:
                while True:
                    try:
                        if gen is None:
                            gen = par(feed)  # starts the pool and dispatches the first tasks
                        res = next(gen)
                    except StopIteration:
                        break
                    except Exception as exc:  # noqa: BLE001 - a worker or the pool died
                        taken = feed.taken_list()
                        lost = [i for i in taken if i not in returned]
                        rest = [i for i in todo if i not in set(taken)]
                        return False, lost, exc, rest
                    returned.add(res.get("index") if isinstance(res, dict) else None)
                    if on_result(res, attempt):
                        return True, [], None, []
            finally:
                if gen is not None:
                    with warnings.catch_warnings():  # "N tasks ... have been cancelled": we know
                        warnings.simplefilter("ignore", UserWarning)
                        gen.close()
        return False, [], None, []

    while pending:
        stopped, lost, error, rest = run_round(pending, None, 1)
        if stopped:
            return True
        if error is None:
            break
        if not lost:
            raise SweepError(f"the worker pool failed: {type(error).__name__}: {error}")
        what = "a worker died" if _is_worker_death(error) else "a task failed"
        on_event(f"{what} ({type(error).__name__}); the {len(lost)} point(s) in flight will be "
                 "retried, each alone, on a fresh pool")
        suspects.extend(lost)
        pending = rest

    # each point that was in flight when its pool died, once more and alone: only the point
    # that kills its worker again is charged with it
    for i in suspects:
        stopped, lost, error, _ = run_round([i], 1, 2)
        if stopped:
            return True
        if error is not None:
            if on_result({"index": i, "status": "failed", "message": _lost_message(error)}, 2):
                return True
    return False


# --------------------------------------------------------------------------------------------
# the whole sweep
# --------------------------------------------------------------------------------------------


def _utc() -> str:
    return datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


@dataclass
class SweepReport:
    out: Path
    journal: Path
    n_points: int
    counts: dict[str, int]
    n_computed: int                 # points computed by this run
    n_resumed: int                  # points taken from the journal
    wall_time_s: float
    stopped_early: bool = False     # --fail-fast
    events: list[str] = field(default_factory=list)

    @property
    def n_failed(self) -> int:
        return sum(self.counts.get(s, 0) for s in FAILURE_STATUSES)

    @property
    def complete(self) -> bool:
        return self.counts.get("pending", 0) == 0

    @property
    def exit_code(self) -> int:
        return 1 if (self.n_failed or self.stopped_early or not self.complete) else 0


class _NullProgress:
    def start(self, *, total: int, done: int, title: str) -> None: ...
    def advance(self, record: dict[str, Any]) -> None: ...
    def note(self, message: str) -> None: ...
    def stop(self) -> None: ...


def check_sweep_output(out: str | os.PathLike, *, resume: bool, force: bool,
                       inputs: Iterable[str | os.PathLike] = (),
                       journal_from: str | os.PathLike | None = None) -> Path:
    """The output checks that need no lock (run before any work, also by the CLI): the path
    and its directory, the names written next to it (journal, lock, the temporary name of the
    HDF5 writes: length, and created and removed once), no clash with an input file."""
    if resume and force:
        raise SweepInputError("--resume and --force exclude each other: --resume continues the "
                              "journal, --force discards it")
    try:
        path = check_output_path(out, force=True)
    except OutputPathError as exc:
        raise SweepInputError(str(exc)) from None
    if path.suffix in (".journal", ".lock"):
        raise SweepInputError(f"{path}: give the HDF5 output name (e.g. results.h5)")
    _check_not_an_input(path, inputs)
    _check_names(path)
    if journal_from is not None:
        _check_journal_from(path, Path(journal_from), resume=resume)
    else:
        _check_existing(path, resume=resume, force=force)
    return path


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.abspath(a) == os.path.abspath(b)


def _check_not_an_input(path: Path, inputs: Iterable[str | os.PathLike]) -> None:
    for given in inputs:
        src = Path(given)
        for written, what in ((path, "--out"), (journal_path(path), "its journal"),
                              (lock_path(path), "its lock file")):
            if _same_file(written, src):
                raise SweepInputError(
                    f"--out {path}: {what} ({written}) would replace the input file {src}; "
                    "give the output another name, e.g. " + str(src.with_suffix(".h5")
                                                                   if src.suffix != ".h5"
                                                                   else src.with_name(src.stem + "-out.h5")))


def _check_names(path: Path) -> None:
    """The names the sweep writes next to ``path`` can be created there. The longest, the
    temporary name of the HDF5 writes (``.NAME.XXXXXXXX.tmp``), was created and removed by
    ``check_output_path`` (so the journal, +8, and the lock, +5, fit too); here the whole path
    against PATH_MAX, and a journal that will be appended to or rewritten."""
    parent = path.parent if str(path.parent) else Path(".")
    try:
        path_max = os.pathconf(parent, "PC_PATH_MAX")
    except (OSError, ValueError):
        path_max = 4096
    temp_name = temp_prefix(path) + "X" * TEMP_RANDOM_CHARS + TEMP_SUFFIX
    full = len(os.fsencode(os.path.abspath(parent / temp_name)))
    if full >= path_max:
        raise SweepInputError(f"--out {path}: path too long ({full} bytes with the temporary "
                              f"name, the limit is {path_max}); give a shorter path")
    jpath = journal_path(path)
    if jpath.exists() and not os.access(jpath, os.W_OK):
        raise SweepInputError(f"{jpath}: the journal is not writable")


def _check_journal_from(path: Path, source: Path, *, resume: bool) -> None:
    """``--journal SOURCE`` (with ``--resume``): continue the sweep recorded in SOURCE into
    ``path``; the new output and its journal must not exist yet (unless SOURCE is its own)."""
    if not resume:
        raise SweepInputError("--journal needs --resume (it names the journal to continue from)")
    if not source.is_file():
        raise SweepInputError(f"--journal {source}: no such file")
    if _same_file(source, journal_path(path)):
        _check_existing(path, resume=True, force=False)
        return
    for existing in (path, journal_path(path)):
        if existing.exists():
            raise SweepInputError(f"{existing}: file exists; --journal {source} copies that "
                                  "journal's records to a new output: give a new --out name")


def _check_existing(path: Path, *, resume: bool, force: bool) -> None:
    jpath = journal_path(path)
    if force:
        return
    if resume:
        if path.exists() and not jpath.exists():
            raise SweepInputError(f"{path}: file exists but there is no journal {jpath.name} to "
                                  "resume from; use --force to overwrite it")
        return
    existing = [p for p in (path, jpath) if p.exists()]
    if existing:
        raise SweepInputError(f"{existing[0]}: file exists; use --resume to continue the sweep "
                              f"recorded in {jpath.name}, or --force to start over")


def check_static_cache(directory: str | os.PathLike) -> None:
    """``--static-cache DIR``: a directory that exists (or can be made) and takes a file."""
    from softdrop_cli.io.atomic import atomic_write

    where = Path(directory)
    try:
        where.mkdir(parents=True, exist_ok=True)
        atomic_write(where / ".write-check", lambda tmp: tmp.write_bytes(b""), dry_run=True)
    except OSError as exc:
        raise SweepInputError(f"--static-cache {directory}: not a writable directory "
                              f"({exc.strerror or exc})") from None


def run_sweep(grid: SweepGrid, out: str | os.PathLike, *, workers: int = 2, backend: str = "loky",
              scheduler: str | None = None, resume: bool = False, force: bool = False,
              fail_fast: bool = False, checkpoint_s: float = 60.0,
              point_fn: Callable[[dict[str, Any]], dict[str, Any]] = run_point,
              progress: Any = None, retry_failed: bool = False,
              scheduler_timeout: float | None = None,
              journal_from: str | os.PathLike | None = None,
              static_cache: str | os.PathLike | None = None) -> SweepReport:
    """Run (or resume) a sweep and write its HDF5 file. See the module docstring.

    ``static_cache``: a directory of resting states (``softdrop_cli.io.static_cache``) the
    velocity points read and fill: points, sweeps and reruns that differ only in t_v, n, the
    dissipation or the threshold solve each static equilibrium and driving force once.  It is
    created and checked writable before any work; the other kinds ignore it.

    ``retry_failed`` (with ``resume``): points whose newest journal record has a failure status
    (failed, not_converged) are computed again, e.g. once a solver that was not available lands;
    the journal keeps both records and the newest one counts.

    ``journal_from`` (with ``resume``): the journal to continue from when it is not the one next
    to ``out`` (e.g. the final write of an earlier run failed): its records are checked against
    the grid hash and copied to the new output's journal; the old journal is left as it is.

    Journal point records that fail their checksum, are malformed, or have NaN where status ok
    promises a number are reported (``SweepReport.events``) and computed again.

    Raises ``SweepInputError`` (nothing computed, nothing written), ``SweepWriteError`` (the
    final file could not be written; the journal holds every point) or ``SweepError``; on
    ``KeyboardInterrupt`` the finished points are in the journal and a partial file is written.
    """
    progress = progress or _NullProgress()
    kind = get_kind(grid.kind)
    path = check_sweep_output(out, resume=resume, force=force, inputs=[grid.path] if grid.path
                              not in ("", "<string>") else [], journal_from=journal_from)
    if backend not in BACKENDS:
        raise SweepInputError(f"--backend {backend}: must be one of {', '.join(BACKENDS)}")
    if backend == "loky" and scheduler is not None:
        raise SweepInputError("--scheduler needs --backend dask")
    if workers < 1:
        raise SweepInputError(f"--workers {workers}: must be >= 1")
    if static_cache is not None:
        check_static_cache(static_cache)
    events: list[str] = []
    cores = usable_cores()
    if scheduler is None and workers > cores:
        events.append(f"note: --workers {workers} capped at the {cores} usable cores of this "
                      "machine" + (" (use --backend dask --scheduler for more)"
                                   if backend == "loky" else ""))
        workers = cores
    jpath = journal_path(path)
    jsource = Path(journal_from) if journal_from is not None else jpath
    copying = not _same_file(jsource, jpath)
    t_start = time.perf_counter()
    started = _utc()

    lock = Lock(path)
    try:
        lock.acquire()
    except LockError as exc:
        raise SweepInputError(str(exc)) from None
    be: _Backend | None = None
    journal: Journal | None = None
    try:
        # not when resuming from a journal: a rerun with nothing left to compute would wait
        # at exit for a worker it never uses (measured: 0.9 s -> 1.8 s per sweep)
        if backend == "loky" and workers == 1 and not (resume and jsource.exists()):
            _prestart_one_worker()
        # again, now that we hold the lock
        if journal_from is not None:
            _check_journal_from(path, jsource, resume=resume)
        else:
            _check_existing(path, resume=resume, force=force)
        results = ResultTable(kind, grid.size)
        contents = None
        kept: list[dict[str, Any]] = []     # the journal records copied by --journal
        if resume and jsource.exists():
            try:
                contents = read_journal(jsource)
            except JournalError as exc:
                raise SweepInputError(str(exc)) from None
            except OSError as exc:
                raise SweepInputError(f"{jsource}: cannot read the journal "
                                      f"({exc.strerror or exc})") from None
            journal_energy = (contents.header or {}).get("energy_functional")
            if journal_energy is not None and journal_energy != grid.energy_functional:
                asked = (f"--energy {grid.energy_option}" if grid.energy_option else
                         f"[model] energy = \"{grid.energy_functional}\" of the grid file")
                raise SweepInputError(
                    f"{jsource}: its points minimise the energy functional "
                    f"{journal_energy!r}, this run asks for {grid.energy_functional!r} "
                    f"({asked}); refusing to resume. Use --force to start over with "
                    f"{grid.energy_functional!r}, or another --out")
            if contents.header is not None and contents.header.get("grid_hash") != grid.grid_hash:
                raise SweepInputError(
                    f"{jsource}: recorded for a different grid or configuration (grid hash "
                    f"{str(contents.header.get('grid_hash'))[:12]}..., this grid "
                    f"{grid.grid_hash[:12]}...); refusing to resume. Use --force to start over, "
                    "or another --out")
            if contents.header is not None:
                events.extend(_take_journal(contents, jsource, grid, kind, results, retry_failed,
                                            kept if copying else None))
                started = contents.header.get("started_utc", started)
            contents.points = []  # the table holds them now (a big journal's dicts are heavy)
        elif copying:
            raise SweepInputError(f"--journal {jsource}: no such file")

        # the whole file once under its temporary name, then removed: every string and
        # attribute of the real file is checked before any point is computed
        meta = {"started_utc": started, "finished_utc": "", "workers": workers,
                "backend": backend, "scheduler": scheduler or "",
                "fft_backend": "", "fft_effort": "", "fft_threads": ""}
        meta.update(_fft_meta(grid))
        try:
            write_sweep_file(path, grid=grid, table=results, meta=dict(meta, wall_time_s=0.0),
                             dry_run=True)
        except Exception as exc:  # noqa: BLE001 - whatever the final write would have hit
            raise SweepInputError(f"--out {path}: a trial write of the HDF5 file failed, nothing "
                                  f"was computed ({type(exc).__name__}: "
                                  f"{' '.join(str(exc).split())[:300]})") from None

        be = open_backend(backend, workers, scheduler, scheduler_timeout)
        meta["workers"] = be.threads() if be.name == "dask" else workers
        meta["scheduler"] = be.scheduler or ""

        # stale temporary files of this output (a writer killed mid-checkpoint); we hold the lock
        for stale in path.parent.glob(temp_prefix(path) + "*.tmp"):
            try:
                stale.unlink()
            except OSError:
                pass
        header = {"grid_hash": grid.grid_hash, "kind": grid.kind, "name": grid.name,
                  "energy_functional": grid.energy_functional,
                  "n_points": grid.size, "grid_file": grid.path, "started_utc": started,
                  "softdrop_version": softdrop_cli.__version__}
        note = {"utc": _utc(), "pid": os.getpid(), "workers": workers, "backend": backend}
        if contents is not None and contents.header is not None:
            old = contents.header.get("softdrop_version")
            if old != softdrop_cli.__version__:
                events.append(f"note: the journal was started by softdrop {old}, "
                              f"this is {softdrop_cli.__version__}")
            if contents.torn:
                events.append(f"note: dropped a torn last line of {jsource.name} (that point is "
                              "computed again)")
        if contents is not None and contents.header is not None and not copying:
            journal = Journal.resume(jpath, contents, note)
        else:
            journal = Journal.create(jpath, header)
            if copying:
                journal.append({"type": "resume", **note, "from_journal": str(jsource)})
                for rec in kept:
                    journal.append({k: v for k, v in rec.items() if k != "checksum"})

        n_resumed = len(results)
        todo = [i for i in range(grid.size) if i not in results]
        computed = 0
        last_write = time.perf_counter()
        checkpoint_failed = False

        def write(final: bool) -> None:
            m = dict(meta, wall_time_s=time.perf_counter() - t_start)
            if final:
                m["finished_utc"] = _utc()
            write_sweep_file(path, grid=grid, table=results, meta=m)

        def checkpoint() -> None:
            """A checkpoint that fails is a note: the journal holds every point."""
            nonlocal checkpoint_failed
            try:
                write(final=False)
            except Exception as exc:  # noqa: BLE001 - disk full, ...; the final write reports
                if not checkpoint_failed:
                    msg = (f"note: a checkpoint of {path.name} could not be written "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]}); the "
                           f"points are safe in {jpath.name}, the sweep goes on")
                    events.append(msg)
                    progress.note(msg)
                checkpoint_failed = True
            else:
                checkpoint_failed = False

        def final_write(final: bool) -> None:
            try:
                write(final=final)
            except Exception as exc:  # noqa: BLE001
                raise SweepWriteError(
                    f"cannot write {path}: {type(exc).__name__}: "
                    f"{' '.join(str(exc).split())[:300]}; all {len(results)} finished points "
                    f"are kept in {jpath}; write the file elsewhere with: softdrop sweep "
                    f"{grid.path} --resume --journal {jpath} --out OTHER.h5") from None

        def on_result(raw: dict[str, Any], attempt: int) -> bool:
            nonlocal computed, last_write
            i = raw.get("index") if isinstance(raw, dict) else None
            if not isinstance(i, int) or not 0 <= i < grid.size:
                raise SweepError(f"a worker returned a result for no point: {raw!r:.200}")
            if i in results:
                return False  # already recorded (a late duplicate): the journal has one per point
            record = normalize_result(raw, kind, i, grid.hashes[i], attempt)
            journal.append(record)
            results.put(i, record)
            computed += 1
            progress.advance(record)
            if checkpoint_s >= 0 and time.perf_counter() - last_write >= checkpoint_s:
                checkpoint()
                last_write = time.perf_counter()
            return fail_fast and record["status"] in FAILURE_STATUSES

        progress.note(f"running on {be.description()}; journal {jpath.name}"
                      + (f"; resuming: {n_resumed} of {grid.size} points done" if contents
                         is not None and contents.header is not None else ""))
        for e in events:
            progress.note(e)
        progress.start(total=grid.size, done=n_resumed, title=grid.name)
        stopped = False
        try:
            if todo:
                make_point = grid.point if static_cache is None else (
                    lambda i: {**grid.point(i), "static_cache": os.path.abspath(static_cache)})
                stopped = execute(todo, make_point, backend=be, on_result=on_result,
                                  on_event=lambda msg: (events.append(msg), progress.note(msg)),
                                  point_fn=point_fn)
        except KeyboardInterrupt:
            progress.stop()
            checkpoint()
            raise
        progress.stop()
        final_write(final=not stopped and len(results) == grid.size)
        counts = results.counts()
        return SweepReport(out=path, journal=jpath, n_points=grid.size, counts=counts,
                           n_computed=computed, n_resumed=n_resumed,
                           wall_time_s=time.perf_counter() - t_start, stopped_early=stopped,
                           events=events)
    finally:
        if journal is not None:
            journal.close()
        if be is not None:
            be.close()
        lock.release()


MAX_RECORD_NOTES = 10


def _take_journal(contents: Any, jsource: Path, grid: SweepGrid, kind: Kind, results: ResultTable,
                  retry_failed: bool, kept: list[dict[str, Any]] | None) -> list[str]:
    """Put the journal's records into ``results`` (the newest record of a point counts; a point
    whose newest record is rejected is computed again); ``kept`` collects the accepted records
    (for --journal). Returns the notes about rejected records."""
    index_of = grid.index_of()
    newest: dict[int, tuple[dict[str, Any] | None, int, str]] = {}
    records = [(rec, line, why) for line, rec, why in contents.rejected]
    records += [(rec, line, "") for rec, line in zip(contents.points, contents.point_lines)]
    records.sort(key=lambda t: t[1])
    for rec, line, why in records:
        why = why or record_problem(rec, kind) or ""
        i = index_of.get(rec.get("hash")) if isinstance(rec, dict) else None
        if i is None:
            i = rec.get("index") if isinstance(rec, dict) else None
            if not why:  # a sound record of another grid: the journal does not fit
                raise SweepInputError(f"{jsource}:{line}: point record {i} does not belong to "
                                      "this grid; the journal is damaged")
            if not (isinstance(i, int) and 0 <= i < grid.size):
                i = -line  # cannot be placed: only reported
        newest[i] = (None if why else rec, line, why)
    notes = []
    for i, (rec, line, why) in sorted(newest.items(), key=lambda t: t[1][1]):
        if rec is None:
            shown = f"point {i}" if i >= 0 else "a point"
            notes.append(f"note: {jsource.name}:{line}: the record of {shown} {why}; not used, "
                         "the point is computed again")
            continue
        if kept is not None:
            kept.append(rec)
        if not (retry_failed and rec["status"] in FAILURE_STATUSES):
            results.put(i, rec)
    if len(notes) > MAX_RECORD_NOTES:
        notes = notes[:MAX_RECORD_NOTES] + [f"note: ... and {len(notes) - MAX_RECORD_NOTES} more "
                                            f"rejected records in {jsource.name}"]
    return notes


def _fft_meta(grid: SweepGrid) -> dict[str, Any]:
    """FFT backend (as actually used, after any fallback) and planner effort of the grid."""
    from softdrop_cli.numerics.fft import backend_info

    num = grid.resolved_config()["scene"]["numerics"]
    backend, effort, threads = num["fft_backend"], num["fft_effort"], num["fft_threads"]
    if isinstance(threads, list):
        info = backend_info(backend, effort, 1)
        threads = ",".join(map(str, threads))
    else:
        info = backend_info(backend, effort, threads)
    return {"fft_backend": str(info["backend"]), "fft_effort": str(effort),
            "fft_threads": str(threads)}

