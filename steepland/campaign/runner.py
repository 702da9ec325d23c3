"""Running a campaign on Dask distributed.

The client resolves the campaign against the .ssp, computes each run's parameters from
(campaign seed, run index), and submits the runs in chunks, one Dask task flying several
runs one after the other (`chunk_size`: up to 8 per task for a large campaign, one for a
small one), a bounded window of tasks at a time: what a task costs the worker's event
loop and the client with its scheduler is paid once per chunk (measured: a few per cent of
a landing at most; most of Dask's share is time-driven, see CLUSTER_CONFIG). A chunk's
records come back together and are stored as they arrive, so a stopped campaign loses at
most the chunks in flight (their runs are flown again on resume), as it lost the runs in
flight before.

Every worker holds the .ssp once: a worker plugin writes the archive's bytes into the
worker's local directory when the worker starts (a worker restarted after a crash gets
it again), and the first run on a worker opens one `Master` on it (the archive and the
FMUs extracted once), which every later run on that worker reuses, FMU instances
included: the first run instantiates them, every later one starts them again with
fmi2Reset (Master's reuse_instances), sets its parameters, initialises and steps them
(tests/test_instance_reuse.py: bit for bit what fresh instances give). After a
run that failed, the worker's master is closed and reopened for the next run, so that
nothing of a failed instance survives. Landings run one at a time per worker process
(a lock; pythonfmu FMUs share one interpreter per process): give workers one thread.

A run's FMU error is caught on the worker and returned as a failed record with the
message; a worker that dies (segfault, os._exit, out of memory) makes Dask retry its
task once elsewhere (CLUSTER_CONFIG on the LocalCluster: allowed-failures 1, and
worker-saturation 1.0, so that a worker holds only the task it flies) and then report
KilledWorker. A chunk of several runs that ends so is split into its runs, each
submitted again as a task of its own, so that only the run that kills its worker is
recorded as failed ("worker crashed: KilledWorker"). Either way the
campaign goes on. No wait on Dask is unbounded: when no task has finished for
`stall_timeout` seconds (a worker that died and was not restarted, a hung one, a result
that cannot be fetched), every run in flight is recorded as failed with the reason (the
worker the scheduler has it on, or that no worker took it) and the campaign stops with a
CampaignError naming them, instead of waiting on a future that may never resolve. Completed records are appended to Parquet (steepland.campaign.store)
every `flush_seconds`, so a stopped campaign resumes where it was.
"""

from __future__ import annotations

import contextlib
import json
import logging
import math
import os
import threading
import time
import warnings
from collections import deque
from pathlib import Path

from ..cosim.result import TOUCHDOWN_COMPONENT as TD_COMPONENT
from . import spec as specmod
from .spec import CampaignError, ResolvedCampaign, file_sha256
from .store import TD_FIELDS, Store, schema

_log = logging.getLogger(__name__)
RECORD = [f"{TD_COMPONENT}.touchdown"] + [f"{TD_COMPONENT}.td_{k}" for k in TD_FIELDS]
#: the diagnostics that feed a dashboard (a campaign's LocalCluster has none), made rare or
#: off: the event loops' tick (20 ms by default, in every worker, nanny and the scheduler),
#: the system monitor (psutil, every 0.5 s) and the worker's statistical profiler (every
#: 10 ms). They cost CPU for every second a landing flies, whatever a task holds: the
#: worker's event loop 24-46 ms and the client with its scheduler 21-40 ms per full approach
#: with them, 8-19 and 12-19 ms without (docs/campaigns.md, "Throughput").
QUIET_DIAGNOSTICS = {"distributed.admin.tick.interval": "1s",
                     "distributed.admin.system-monitor.interval": "5s",
                     "distributed.worker.profile.enabled": False}
#: settings of the LocalCluster: a task whose worker dies is retried once, then KilledWorker;
#: a worker holds one task at a time (worker-saturation 1.0), so that a crash takes down only
#: the chunk that was flying, not one queued behind it; and QUIET_DIAGNOSTICS
CLUSTER_CONFIG = {"distributed.scheduler.allowed-failures": 1,
                  "distributed.scheduler.worker-saturation": 1.0, **QUIET_DIAGNOSTICS}
#: how long a LocalCluster waits for a crashed worker's restart to register before it closes
#: that worker's nanny for good (distributed's default, 15 s, is shorter than a restart on a
#: loaded machine: both workers were seen closed so, and the campaign then waited for ever;
#: docs/campaigns.md, "No unbounded wait"). A campaign sets it to its stall_timeout.
LOST_WORKER_TIMEOUT = "distributed.deploy.lost-worker-timeout"
#: the most runs one Dask task flies (a full paper approach is about 0.6 s of CPU: a chunk
#: of 8 is a progress update every few seconds per worker)
MAX_CHUNK = 8
#: at least this many chunks per worker, so that the last chunk leaves the other worker idle
#: for at most a sixteenth of its runs (24-32 runs on 2 workers: one run per task). The
#: workers are inside a run 97-100 % of the wall time with 1, 4 or 8 runs a task; the 24-39 %
#: once seen lost with chunks of 3-4 was the shared machine's load (docs/campaigns.md,
#: "Throughput")
CHUNKS_PER_WORKER = 16
#: the longest the client waits for the next finished task (s) before it records the runs in
#: flight as failed and stops: a chunk of MAX_CHUNK full approaches is about 5 s of CPU, ten
#: times that on a machine loaded 10 deep, and a restarted worker is back within seconds
STALL_TIMEOUT = 600.0
#: test hooks: comma-separated run indices whose worker process exits abruptly (CRASH_ENV) or
#: never returns (HANG_ENV)
#: the longest the client waits to fetch the result of a task that has finished (s): a few
#: records, a gather away; longer means the result was lost with its worker
RESULT_TIMEOUT = 60.0
CRASH_ENV = "STEEPLAND_CAMPAIGN_CRASH_RUNS"
HANG_ENV = "STEEPLAND_CAMPAIGN_HANG_RUNS"

# ---- worker side -------------------------------------------------------------------------

_SSP_PATHS: dict[str, str] = {}
_MASTERS: dict[str, object] = {}
_LOCK = threading.Lock()
STATS = {"opened": 0, "runs": 0}


try:
    from distributed.diagnostics.plugin import WorkerPlugin
except ImportError:  # pragma: no cover - distributed is a dependency
    WorkerPlugin = object


class SSPPlugin(WorkerPlugin):
    """Puts the campaign's .ssp on every worker, once per worker process."""

    def __init__(self, sha: str, data: bytes):
        self.sha = sha
        self.data = data

    def setup(self, worker) -> None:
        path = Path(worker.local_directory) / f"steepland-{self.sha[:16]}.ssp"
        if not path.exists():
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(self.data)
            os.replace(tmp, path)
        _SSP_PATHS[self.sha] = str(path)

    def teardown(self, worker) -> None:
        close_masters()


def close_masters() -> None:
    with _LOCK:
        for sha in list(_MASTERS):
            _discard(sha)


def _discard(sha: str) -> None:
    m = _MASTERS.pop(sha, None)
    if m is not None:
        try:
            m.close()
        except Exception:  # noqa: BLE001 - a broken instance must not stop the worker
            pass


def _master(sha: str, fallback: str, reuse: bool):
    from ..cosim.master import Master
    m = _MASTERS.get(sha)
    if m is None:
        m = Master(_SSP_PATHS.get(sha, fallback), {}, reuse_instances=reuse)
        _MASTERS[sha] = m
        STATS["opened"] += 1
    return m


def _worker_name() -> str:
    try:
        from distributed import get_worker
        return f"{get_worker().address} pid {os.getpid()}"
    except (ImportError, ValueError):
        return f"local pid {os.getpid()}"


def _hooked(env: str, run: int) -> bool:
    runs = os.environ.get(env, "")
    return bool(runs) and str(run) in runs.split(",")


def execute(task: dict, sha: str, fallback_ssp: str, reuse: bool = True) -> dict:
    """Fly one run; never raises for a model or master error (the record says failed)."""
    run = task["run"]
    if _hooked(CRASH_ENV, run):
        os._exit(70)  # simulate a worker crash (tests)
    if _hooked(HANG_ENV, run):
        threading.Event().wait()  # simulate a hung worker (tests)
    rec = {"run": run, "case": task["case"], "case_label": task["case_label"], "status": "ok", "error": None,
           "landed": False, "worker": _worker_name()}
    rec.update({f"td_{k}": math.nan for k in TD_FIELDS})
    t0 = time.perf_counter()
    record = RECORD + [r for r in task["record"] if r not in RECORD]
    with _LOCK:
        try:
            m = _master(sha, fallback_ssp, reuse)
            for c in m.components.values():
                c.messages.clear()
            m.parameters = m.check_parameters(task["parameters"])
            res = m.run(task["stop_time"], record=record)
            STATS["runs"] += 1
            rec.update(res.row(task["record"]))   # the landing as its campaign row
            if not reuse:
                _discard(sha)
        except Exception as exc:  # noqa: BLE001 - every failure is a result
            rec["status"] = "failed"
            rec["error"] = f"{type(exc).__name__}: {exc}"
            rec["stopped_at"] = math.nan
            _discard(sha)
    rec["wall_s"] = time.perf_counter() - t0
    return rec


def execute_chunk(tasks: list[dict], sha: str, fallback_ssp: str, reuse: bool = True) -> list[dict]:
    """Fly several runs one after the other in one Dask task: one record per run, as `execute`."""
    return [execute(task, sha, fallback_ssp, reuse) for task in tasks]


def chunk_size(runs: int, workers: int) -> int:
    """Runs per Dask task: MAX_CHUNK, or fewer so that every worker gets CHUNKS_PER_WORKER chunks."""
    return max(1, min(MAX_CHUNK, runs // (CHUNKS_PER_WORKER * max(1, workers))))


# ---- client side ----------------------------------------------------------------------------

def _failed(task: dict, reason: str) -> dict:
    rec = {"run": task["run"], "case": task["case"], "case_label": task["case_label"], "status": "failed",
           "error": reason, "landed": False, "worker": None, "stopped_at": math.nan, "wall_s": math.nan}
    rec.update({f"td_{k}": math.nan for k in TD_FIELDS})
    return rec


def _as_float(v):
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    return None


class Campaign:
    """A campaign file bound to a system and a results directory."""

    def __init__(self, campaign: str | Path | specmod.CampaignSpec, ssp: str | Path, out: str | Path | None = None):
        self.spec = campaign if isinstance(campaign, specmod.CampaignSpec) else specmod.load(campaign)
        self.ssp = Path(ssp).resolve()
        if not self.ssp.exists():
            raise CampaignError(f"{ssp}: no system archive; run `steepland build` first")
        self.resolved = ResolvedCampaign(self.spec, self.ssp)
        self.out = Path(out) if out is not None else Path("results") / "campaigns" / self.spec.name
        self.ssp_sha = file_sha256(self.ssp)
        self.varied = self.resolved.varied()
        self.schema = schema(self.varied, self.spec.record, {k: v.unit for k, v in self.resolved.variables.items()})

    def identity(self) -> dict:
        text = self.spec.path.read_text() if self.spec.path else json.dumps(self.spec.raw, default=str)
        return {"name": self.spec.name, "spec_hash": self.resolved.identity(), "ssp_sha256": self.ssp_sha,
                "ssp": str(self.ssp), "runs": self.spec.runs, "seed": self.spec.seed, "campaign_text": text,
                "campaign_file": str(self.spec.path) if self.spec.path else None,
                "skipped_dispersions": self.resolved.skipped, "report": self.spec.report,
                "varied": self.varied, "case_labels": self.resolved.case_labels}

    def task(self, run: int) -> dict:
        params = self.resolved.parameters(run)
        n_cases = len(self.resolved.cases)
        case = run % n_cases if n_cases else -1
        return {"run": run, "case": case, "case_label": self.resolved.case_labels[case] if n_cases else "",
                "parameters": params, "stop_time": self.spec.stop_time, "record": list(self.spec.record)}

    def complete(self, task: dict, rec: dict) -> dict:
        params = task["parameters"]
        for k in self.varied:
            rec[f"p.{k}"] = _as_float(params.get(k))
        rec["parameters"] = json.dumps(params, sort_keys=True)
        return rec

    # ------------------------------------------------------------------------------------
    def run(self, workers: int | None = None, scheduler: str | None = None, client=None,
            max_runs: int | None = None, retry_failed: bool = False, progress: bool = True,
            flush_seconds: float = 2.0, reuse: bool = True, chunk: int | None = None,
            stall_timeout: float = STALL_TIMEOUT) -> dict:
        """Run the campaign's missing runs (all of them, or at most `max_runs` this time).

        workers=0 runs in this process without Dask (debugging). chunk: runs per Dask task
        (None: `chunk_size` of the runs to do and the workers); the records are the same.
        stall_timeout: the longest wait for the next finished Dask task (s); then the runs in
        flight are recorded as failed and CampaignError names them."""
        if chunk is not None and (not isinstance(chunk, int) or chunk < 1):
            raise CampaignError(f"chunk = {chunk!r}: the runs per Dask task must be a whole number >= 1")
        if not (isinstance(stall_timeout, (int, float)) and 0.0 < stall_timeout < math.inf):
            raise CampaignError(f"stall_timeout = {stall_timeout!r}: the wait for a Dask result must be "
                                "a finite number of seconds > 0")
        store = Store(self.out)
        store.open(self.identity())
        try:
            done = store.done()
            todo = [i for i in range(self.spec.runs)
                    if i not in done or (retry_failed and done[i] != "ok")]
            if max_runs is not None:
                todo = todo[:max_runs]
            t0 = time.perf_counter()
            stats = {"out": str(self.out), "runs": self.spec.runs, "stored_before": len(done),
                     "submitted": len(todo), "ok": 0, "failed": 0, "landed": 0, "interrupted": False}
            from tqdm import tqdm
            bar = tqdm(total=self.spec.runs, initial=len(done) - sum(1 for i in todo if i in done),
                       disable=not progress, unit="run", desc=self.spec.name, dynamic_ncols=True)
            buffer: list[dict] = []
            last_flush = time.monotonic()

            def take(rec: dict) -> None:
                nonlocal last_flush
                buffer.append(rec)
                stats["ok" if rec["status"] == "ok" else "failed"] += 1
                stats["landed"] += bool(rec.get("landed"))
                bar.update(1)
                bar.set_postfix(failed=stats["failed"], refresh=False)
                if time.monotonic() - last_flush >= flush_seconds or len(buffer) >= 1000:
                    store.append(buffer, self.schema)
                    buffer.clear()
                    last_flush = time.monotonic()

            try:
                if not todo:
                    pass
                elif workers == 0 and client is None and scheduler is None:
                    for i in todo:
                        task = self.task(i)
                        take(self.complete(task, execute(task, self.ssp_sha, str(self.ssp), reuse)))
                    close_masters()
                else:
                    self._run_dask(todo, take, workers, scheduler, client, reuse, chunk, stall_timeout)
            except KeyboardInterrupt:
                stats["interrupted"] = True
            finally:
                store.append(buffer, self.schema)
                buffer.clear()
                bar.close()
            stats["wall_s"] = time.perf_counter() - t0
            stats["stored"] = len(store.done())
            ran = stats["ok"] + stats["failed"]
            stats["landings_per_minute"] = 60.0 * stats["landed"] / stats["wall_s"] if ran else 0.0
            return stats
        finally:
            store.close()

    def _run_dask(self, todo, take, workers, scheduler, client, reuse, chunk, stall_timeout) -> None:
        import queue

        import dask
        from distributed import Client, LocalCluster
        from distributed.scheduler import KilledWorker

        cluster = own_client = None
        held = contextlib.ExitStack()
        if client is None:
            if scheduler:
                client = own_client = Client(scheduler)
            else:
                n = workers or os.cpu_count() or 1
                # read by the LocalCluster whenever a worker leaves, so held while it lives
                held.enter_context(dask.config.set({LOST_WORKER_TIMEOUT: f"{stall_timeout:g}s"}))
                with dask.config.set(CLUSTER_CONFIG), warnings.catch_warnings():
                    warnings.simplefilter("ignore", UserWarning)  # "port 8787 in use" of its HTTP server
                    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR)
                client = own_client = Client(cluster)
        try:
            plugin = f"steepland-ssp-{self.ssp_sha[:16]}"
            client.register_plugin(SSPPlugin(self.ssp_sha, self.ssp.read_bytes()), name=plugin)
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            window = max(8, 4 * n_workers)
            size = chunk or chunk_size(len(todo), n_workers)
            pending = deque(todo[i:i + size] for i in range(0, len(todo), size))
            chunks: dict[str, list[dict]] = {}
            futures: dict[str, object] = {}
            finished = queue.SimpleQueue()   # futures as they finish (the callback's thread puts them)
            again: dict[int, int] = {}       # run -> how often it was flown again alone (_again)
            tag = self.ssp_sha[:8] + self.resolved.identity()[:8]

            def submit() -> None:
                tasks = [self.task(i) for i in pending.popleft()]
                fut = client.submit(execute_chunk, tasks, self.ssp_sha, str(self.ssp), reuse,
                                    key=f"steepland-runs-{tag}-{tasks[0]['run']}-{len(tasks)}-{time.monotonic_ns()}",
                                    pure=False)
                chunks[fut.key] = tasks
                futures[fut.key] = fut
                fut.add_done_callback(finished.put)

            for _ in range(min(window, len(pending))):
                submit()
            try:
                while futures:
                    # bounded: a future whose worker died and was not restarted may never
                    # resolve (_stalled)
                    try:
                        fut = finished.get(timeout=stall_timeout)
                    except queue.Empty:
                        fut = None
                    if fut is None:
                        self._stalled(client, futures, chunks, take, stall_timeout, len(pending))
                    tasks = chunks[fut.key]
                    try:
                        recs = fut.result(timeout=min(RESULT_TIMEOUT, stall_timeout))
                    except TimeoutError:
                        # finished, but its result is gone with its worker: the scheduler then
                        # computes the task again, which was seen to wait for ever under load
                        # (docs/campaigns.md, "Failures"); flown again as new tasks instead
                        recs = self._again(tasks, again, "its result was lost with its worker")
                    except Exception as exc:  # noqa: BLE001
                        if isinstance(exc, KilledWorker):
                            # under load the scheduler also counts a run queued on the worker, or
                            # computed again after it, against a crash: one more try as a new task
                            recs = self._again(tasks, again, f"worker crashed: KilledWorker: {exc}")
                        else:
                            recs = [_failed(tasks[0], f"{type(exc).__name__}: {exc}")] if len(tasks) == 1 else None
                    del chunks[fut.key], futures[fut.key]
                    fut.release()
                    if recs is None:   # a chunk or a result lost: its runs again, one per task
                        pending.extendleft([t["run"]] for t in reversed(tasks))
                    else:
                        for task, rec in zip(tasks, recs):
                            take(self.complete(task, rec))
                    while pending and len(futures) < window:
                        submit()
            except BaseException:
                if futures:
                    client.cancel(list(futures.values()))
                raise
            if scheduler and cluster is None:
                try:  # leave an existing cluster as it was (a client handed in keeps it: the next campaign)
                    client.unregister_worker_plugin(plugin)
                except Exception:  # noqa: BLE001
                    pass
        finally:
            if own_client is not None:
                own_client.close()
            if cluster is not None:
                cluster.close()
            held.close()

    def _again(self, tasks: list[dict], again: dict, reason: str) -> list[dict] | None:
        """A task lost (its worker died, or its result with it): None to fly its runs again,
        one per task; a run lost again after it was flown again alone is recorded as failed."""
        if len(tasks) > 1:
            return None
        run = tasks[0]["run"]
        again[run] = again.get(run, 0) + 1
        if again[run] > 1:
            return [_failed(tasks[0], reason)]
        _log.warning("%s: run %d lost (%s): flown again", self.spec.name, run, reason[:80])
        return None

    def _stalled(self, client, futures, chunks, take, stall_timeout, not_submitted) -> None:
        """No task finished for stall_timeout seconds: record every run in flight as failed,
        with where the scheduler has its task, drop the futures and raise CampaignError."""
        ask = min(30.0, stall_timeout)
        try:   # bounded too: the scheduler itself may be what is stuck
            processing = client.sync(client.scheduler.processing, callback_timeout=ask)
        except Exception:  # noqa: BLE001
            processing = None
        on = {key: worker for worker, keys in (processing or {}).items() for key in keys}
        failed = []
        for key, tasks in chunks.items():
            if key in on:
                where = f"its task was on worker {on[key]}, which did not return it (hung or lost)"
            elif processing is None:
                where = f"the scheduler did not say where its task was within {ask:g} s"
            else:
                where = f"no worker took its task ({len(processing)} Dask workers connected)"
            runs = [t["run"] for t in tasks]
            chunk = f" (one task with runs {runs[0]}-{runs[-1]})" if len(runs) > 1 else ""
            for task in tasks:
                take(self.complete(task, _failed(task, f"no result within {stall_timeout:g} s{chunk}: {where}")))
            failed += runs
        for fut in futures.values():
            fut.release()
        futures.clear()
        chunks.clear()
        failed.sort()
        shown = ", ".join(map(str, failed[:20])) + (", ..." if len(failed) > 20 else "")
        raise CampaignError(
            f"{self.spec.name}: no Dask task finished within {stall_timeout:g} s; runs {shown} recorded as "
            f"failed with the reason, {not_submitted} runs not submitted. The records are stored in "
            f"{self.out}: run the campaign again to resume (--retry-failed flies the failed runs again)")


def run_campaign(campaign, ssp, out=None, **kwargs) -> dict:
    return Campaign(campaign, ssp, out).run(**kwargs)
