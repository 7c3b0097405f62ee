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

joblib runs ``n_jobs=1`` in the calling process, so a single worker is run as a pool of two
processes with one task in flight at a time: a crash of a point never takes the journal writer
down.
"""

from __future__ import annotations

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
from softdrop_cli.store import OutputPathError, check_output_path
from softdrop_cli.sweep.grid import Grid
from softdrop_cli.sweep.journal import (
    Journal,
    JournalError,
    Lock,
    LockError,
    journal_path,
    read_journal,
)
from softdrop_cli.sweep.kinds import STATUS_CODE, STATUSES, Kind, get_kind
from softdrop_cli.sweep.store import ResultTable, temp_prefix, write_sweep_file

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
]

BACKENDS = ("loky", "dask")
SCHEDULER_TIMEOUT = "10s"  # connecting to --scheduler ADDRESS
THREAD_ENV_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                   "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
FAILURE_STATUSES = frozenset(s.name for s in STATUSES if s.failure)


class SweepInputError(Exception):
    """Refused before any work (bad output path, lock held, journal mismatch, bad backend)."""


class SweepError(Exception):
    """The sweep could not go on (the execution backend itself failed)."""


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
    if caught:
        kinds_seen = list(dict.fromkeys(f"{w.category.__name__}: {' '.join(str(w.message).split())}"
                                        for w in caught))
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
    record = {
        "type": "point",
        "index": int(index),
        "hash": point_hash,
        "status": status,
        "message": message,
        "values": {f.name: num(raw.get(f.name, nan)) for f in kind.fields},
        "error_estimate": {f.name: num(errors.get(f.name, nan)) for f in kind.fields if f.error},
        "wall_time_s": num(raw.get("wall_time_s", nan)),
        "pid": raw.get("pid"),
        "attempt": attempt,
    }
    return record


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
            n_jobs = max(2, self.workers)
            pre = 1 if (concurrent == 1 or self.workers == 1) else "2*n_jobs"
            cfg = parallel_config(backend="loky", inner_max_num_threads=1)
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


def open_backend(name: str, workers: int, scheduler: str | None) -> _Backend:
    """Set up the execution backend. Raises ``SweepInputError`` for what the user can fix."""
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
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT, set_as_default=False)
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError for bad URLs
            raise SweepInputError(f"--scheduler {scheduler}: cannot connect to the dask scheduler "
                                  f"({type(exc).__name__}: {exc})") from None
        return _Backend("dask", workers, scheduler, client)
    # loopback only: the scheduler, the workers and their nannies listen on 127.0.0.1
    # (joblib computes in the calling process when the cluster has a single thread, so one
    # worker is run as two with one task in flight, as for loky)
    cluster = LocalCluster(n_workers=max(2, workers), threads_per_worker=1, processes=True,
                           host="127.0.0.1", scheduler_port=0, dashboard_address=None,
                           silence_logs=logging.ERROR)
    client = Client(cluster, set_as_default=False)
    return _Backend("dask", workers, None, client, cluster)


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


def check_sweep_output(out: str | os.PathLike, *, resume: bool, force: bool) -> Path:
    """The output checks that need no lock (run before any work, also by the CLI)."""
    if resume and force:
        raise SweepInputError("--resume and --force exclude each other: --resume continues the "
                              "journal, --force discards it")
    try:
        path = check_output_path(out, force=True)
    except OutputPathError as exc:
        raise SweepInputError(str(exc)) from None
    if path.suffix in (".journal", ".lock"):
        raise SweepInputError(f"{path}: give the HDF5 output name (e.g. results.h5)")
    _check_existing(path, resume=resume, force=force)
    return path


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


def run_sweep(grid: Grid, out: str | os.PathLike, *, workers: int = 2, backend: str = "loky",
              scheduler: str | None = None, resume: bool = False, force: bool = False,
              fail_fast: bool = False, checkpoint_s: float = 60.0,
              point_fn: Callable[[dict[str, Any]], dict[str, Any]] = run_point,
              progress: Any = None, retry_failed: bool = False) -> SweepReport:
    """Run (or resume) a sweep and write its HDF5 file. See the module docstring.

    ``retry_failed`` (with ``resume``): points whose newest journal record has a failure status
    (failed, not_converged) are computed again, e.g. once a solver that was not available lands;
    the journal keeps both records and the newest one counts.

    Raises ``SweepInputError`` (nothing computed, nothing written) or ``SweepError``; on
    ``KeyboardInterrupt`` the finished points are in the journal and a partial file is written.
    """
    progress = progress or _NullProgress()
    kind = get_kind(grid.kind)
    path = check_sweep_output(out, resume=resume, force=force)
    if backend not in BACKENDS:
        raise SweepInputError(f"--backend {backend}: must be one of {', '.join(BACKENDS)}")
    if backend == "loky" and scheduler is not None:
        raise SweepInputError("--scheduler needs --backend dask")
    if workers < 1:
        raise SweepInputError(f"--workers {workers}: must be >= 1")
    jpath = journal_path(path)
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
        _check_existing(path, resume=resume, force=force)  # again, now that we hold the lock
        results = ResultTable(kind, grid.size)
        contents = None
        if resume and jpath.exists():
            try:
                contents = read_journal(jpath)
            except JournalError as exc:
                raise SweepInputError(str(exc)) from None
            if contents.header is not None and contents.header.get("grid_hash") != grid.grid_hash:
                raise SweepInputError(
                    f"{jpath}: recorded for a different grid or configuration (grid hash "
                    f"{str(contents.header.get('grid_hash'))[:12]}..., this grid "
                    f"{grid.grid_hash[:12]}...); refusing to resume. Use --force to start over, "
                    "or another --out")
            if contents.header is not None:
                index_of = grid.index_of()
                newest: dict[int, dict[str, Any]] = {}
                for rec in contents.points:
                    i = index_of.get(rec.get("hash"))
                    if i is None or rec.get("status") not in STATUS_CODE:
                        raise SweepInputError(f"{jpath}: point record {rec.get('index')} does not "
                                              "belong to this grid; the journal is damaged")
                    newest[i] = rec
                for i, rec in newest.items():
                    if not (retry_failed and rec["status"] in FAILURE_STATUSES):
                        results.put(i, rec)
                started = contents.header.get("started_utc", started)
        be = open_backend(backend, workers, scheduler)

        # stale temporary files of this output (a writer killed mid-checkpoint); we hold the lock
        for stale in path.parent.glob(temp_prefix(path) + "*.tmp"):
            try:
                stale.unlink()
            except OSError:
                pass
        header = {"grid_hash": grid.grid_hash, "kind": grid.kind, "name": grid.name,
                  "n_points": grid.size, "grid_file": grid.path, "started_utc": started,
                  "softdrop_version": softdrop_cli.__version__}
        events: list[str] = []
        if contents is not None and contents.header is not None:
            old = contents.header.get("softdrop_version")
            if old != softdrop_cli.__version__:
                events.append(f"note: the journal was started by softdrop {old}, "
                              f"this is {softdrop_cli.__version__}")
            if contents.torn:
                events.append(f"note: dropped a torn last line of {jpath.name} (that point is "
                              "computed again)")
            journal = Journal.resume(jpath, contents, {"utc": _utc(), "pid": os.getpid(),
                                                       "workers": workers, "backend": backend})
        else:
            journal = Journal.create(jpath, header)

        n_resumed = len(results)
        todo = [i for i in range(grid.size) if i not in results]
        computed = 0
        last_write = time.perf_counter()
        meta = {"started_utc": started, "finished_utc": "",
                "workers": be.threads() if be.name == "dask" else workers,
                "backend": backend, "scheduler": scheduler or "",
                "fft_backend": "", "fft_effort": "", "fft_threads": ""}
        meta.update(_fft_meta(grid))

        def write(final: bool) -> None:
            m = dict(meta, wall_time_s=time.perf_counter() - t_start)
            if final:
                m["finished_utc"] = _utc()
            write_sweep_file(path, grid=grid, table=results, meta=m)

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
                write(final=False)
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
                stopped = execute(todo, grid.point, backend=be, on_result=on_result,
                                  on_event=lambda msg: (events.append(msg), progress.note(msg)),
                                  point_fn=point_fn)
        except KeyboardInterrupt:
            progress.stop()
            write(final=False)
            raise
        progress.stop()
        write(final=not stopped and len(results) == grid.size)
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


def _fft_meta(grid: Grid) -> dict[str, Any]:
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

