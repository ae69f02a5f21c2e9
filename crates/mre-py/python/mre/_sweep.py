"""``mre.sweep``: many runs as one tidy table (issue 16 §4, §5).

Each run is a job (record × level × configuration × sample); the jobs run in Rust
(``mre._mre._run_jobs``, the GIL released) in batches, on threads of this process or on the
workers of a Dask cluster. A run is deterministic and the rows are put back in job order, so
the table does not depend on where or in which order the runs went.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence

from ._mre import MreError, Record, _config_json, _index_columns, _run_jobs
from .results import SimulationResult
from .runs import _variants
from ._types import bool_arg, int_arg, iterable_arg
from ._views import sweep_frame_class

if TYPE_CHECKING:
    import pandas as pd

#: Identifier columns of the table, before the indices.
ID_COLUMNS = ["record", "level_g", "configuration", "controller", "sample", "scale", "pga_g"]


def index_columns() -> List[str]:
    """The index columns J1 … J12 (the names of ``suite.csv``, units in the suffix)."""
    return [c for c, _, _ in _index_columns()]


def index_definitions() -> Dict[str, str]:
    """Column → definition and unit of each index, as the Rust suite defines them."""
    return {c: f"{d} ({u})" for c, d, u in _index_columns()}


def _run_batch(jobs: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Runs a batch of jobs (module level, so that Dask workers can import it)."""
    return list(_run_jobs(jobs))


def _listed(name: str, value: Any) -> list:
    if isinstance(value, (str, bytes, Record)) or value is None:
        raise TypeError(
            f"{name} must be a list, got {type(value).__name__} {value!r}"
            + (f": write {name}=[{value!r}]" if isinstance(value, (str, Record)) else "")
        )
    return iterable_arg(name, value, "a list")


def _record_name(r: Any) -> str:
    if isinstance(r, Record):
        return r.name
    return os.fspath(r) if not isinstance(r, str) else r


def _bound_variants(variants: Mapping[str, Any]):
    """Splits ``variants`` into the bound variants (``{"label": {"bound": {...}}}``: the
    clairvoyant schedule, with :func:`mre.bound`'s settings) and the others, in order:
    ``[(position, label, bound settings, own settings or None)]`` and the rest."""
    bounds, rest = [], {}
    for pos, (label, spec) in enumerate(variants.items()):
        if isinstance(spec, Mapping) and "bound" in spec:
            if not isinstance(label, str):
                raise TypeError(f"sweep: variant labels must be str, got {label!r}")
            if "controller" in spec:
                raise MreError(
                    f"sweep: variant {label!r} has both \"bound\" and \"controller\": a variant "
                    "is a bound or a controller's run"
                )
            b = spec["bound"]
            if not isinstance(b, Mapping):
                raise TypeError(
                    f"sweep: variant {label!r}: \"bound\" must be a dict of mre.bound settings "
                    f"(objective, weights, rate_penalty, max_time_s, max_iter, starts, coarse_blocks, "
                    f"lbfgs_memory), got {b!r}"
                )
            own = {k: v for k, v in spec.items() if k != "bound"}
            bounds.append((pos, label, dict(b), own or None))
        else:
            rest[label] = spec
    return bounds, rest


def _jobs(records, levels, variants, samples, duration, config, settings, keep_traces):
    base_cfg = config
    if samples is not None:
        base_cfg = json.loads(_config_json(config))
    jobs, ids = [], []
    for r in records:
        for lvl in levels:
            for label, controller, own, bound in variants:
                for k in (range(samples) if samples is not None else [None]):
                    cfg = base_cfg
                    if k is not None:
                        cfg = json.loads(json.dumps(base_cfg))
                        cfg.setdefault("sensors", {})["seed"] = k
                    merged = dict(settings or {})
                    merged.update(own or {})
                    job = {
                        "record": r, "level_g": lvl, "controller": controller,
                        "settings": merged or None, "config": cfg, "duration": duration,
                        "label": f"{label} on {_record_name(r)}"
                                 + (f" at {lvl} g" if lvl is not None else "")
                                 + (f", sample {k}" if k is not None else ""),
                        "keep_trace": keep_traces,
                    }
                    if bound is not None:
                        # A bound job: the clairvoyant schedule; Rust names its controller.
                        job["bound"], job["controller"] = bound, None
                    jobs.append(job)
                    ids.append((_record_name(r), lvl, label, controller, k))
    return jobs, ids


def _progress_bar(total: int, enabled: bool):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm  # type: ignore[import-untyped]
    except ImportError:
        return None
    return tqdm(total=total, unit="run", desc="mre.sweep")


def _batches(n: int, size: int) -> List[range]:
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


def _run_threads(jobs, batches, threads, bar):
    out: Dict[int, List[Dict[str, Any]]] = {}
    if threads == 1:
        for b, idx in enumerate(batches):
            out[b] = _run_batch([jobs[i] for i in idx])
            if bar is not None:
                bar.update(len(idx))
        return out
    pool = cf.ThreadPoolExecutor(max_workers=threads, thread_name_prefix="mre-sweep")
    futures = {pool.submit(_run_batch, [jobs[i] for i in idx]): b for b, idx in enumerate(batches)}
    try:
        pending = set(futures)
        while pending:
            # Short waits keep the main thread responsive to Ctrl-C.
            done, pending = cf.wait(pending, timeout=0.05, return_when=cf.FIRST_COMPLETED)
            for f in done:
                b = futures[f]
                out[b] = f.result()
                if bar is not None:
                    bar.update(len(batches[b]))
    except BaseException:
        for f in futures:
            f.cancel()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out


def _run_dask(jobs, batches, client, bar):
    try:
        from distributed import as_completed  # type: ignore[import-untyped]
    except ImportError as e:  # pragma: no cover - only without distributed
        raise ImportError("sweep(client=...) needs dask.distributed: pip install 'mre[dask]'") from e
    futures = [client.submit(_run_batch, [jobs[i] for i in idx], pure=False) for idx in batches]
    index = {f.key: b for b, f in enumerate(futures)}
    out: Dict[int, List[Dict[str, Any]]] = {}
    try:
        for f in as_completed(futures):
            b = index[f.key]
            out[b] = f.result()
            if bar is not None:
                bar.update(len(batches[b]))
    except BaseException:
        client.cancel(futures)
        raise
    return out


def sweep(
    records: Sequence[Any] = ("elcentro",),
    levels: Optional[Sequence[float]] = None,
    controllers: Optional[Sequence[str]] = None,
    variants: Optional[Mapping[str, Mapping[str, Any]]] = None,
    settings: Optional[Mapping[str, Any]] = None,
    samples: Optional[int] = None,
    duration: Optional[float] = None,
    config: Any = None,
    client: Any = None,
    progress: bool = False,
    keep_traces: bool = False,
    threads: Optional[int] = None,
    batch_size: Optional[int] = None,
) -> "pd.DataFrame":
    """Runs every record × level × configuration (× sample) and returns a tidy
    ``pandas.DataFrame``, one row per run, in that nested order.

    Args:
        records: bundled names (``"elcentro"``, ``"corralitos-000"``, …), paths or
            :class:`Record` objects (a list; a bare string is refused).
        levels: target peak ground accelerations (g); ``None``: each record as it is
            (column ``level_g`` NaN).
        controllers: controller names (default ``["fixed-base", "passive"]`` when no
            ``variants`` are given), each run with ``settings``.
        variants: labelled configurations, as for :func:`mre.compare`:
            ``{"passive-3A": {"controller": "passive", "current_a": 3.0}}``; run after the
            ``controllers``. A variant ``{"bound": {...}}`` is the clairvoyant schedule of
            each record and level (:func:`mre.bound`, the physical limit), with
            :func:`mre.bound`'s settings in the dict (``objective``, ``weights``,
            ``rate_penalty``, ``max_time_s``, ``max_iter``, ``starts``, ``coarse_blocks``,
            ``lbfgs_memory``), e.g.
            ``{"limit-j2": {"bound": {"objective": "j2", "max_iter": 50}}}``; its
            ``controller`` column reads ``clairvoyant-<objective>``. A bound stopped by
            ``max_time_s`` depends on the machine's speed; one stopped by ``max_iter`` does
            not.
        settings: keyword settings for every run (``dt``, ``ts``, ``stop_stroke_m``, or a
            controller setting every listed controller takes); a variant's own settings go
            on top (give controller-specific settings there).
        samples: ``n`` repeats each run with the sensor-noise seeds 0 … n − 1
            (``[sensors] seed``; meaningful when ``config`` sets sensor noise). Column
            ``sample`` holds the seed (``-1`` without samples).
        duration: seconds of each record to run (default the whole record).
        config: base configuration (TOML path or dict), as for :func:`mre.simulate`.
        client: a ``dask.distributed.Client``: the batches go to its workers (which must
            have ``mre`` installed); the table is the same as without it.
        progress: a tqdm progress bar if tqdm is installed (else nothing).
        keep_traces: add a column ``result`` holding each run's
            :class:`SimulationResult` (time histories).
        threads: local worker threads (default the number of CPUs; 1: serial in the calling
            thread). Not used with ``client``.
        batch_size: runs per task (default 1 on threads, about 4 tasks per Dask worker).

    Columns: ``record``, ``level_g`` (g), ``configuration`` (label), ``controller``,
    ``sample``, ``scale`` (the factor applied to the record), ``pga_g`` (g, as run), then the
    indices J1 … J12 of ``mre-sim suite`` (:func:`mre.index_definitions`; ``J12_diverged`` 1
    for a diverged run) and ``diverged_at_s`` (s, NaN if it did not). Ctrl-C stops the call
    (``KeyboardInterrupt``); queued runs are cancelled. In a notebook the table shows as a
    per-configuration summary (runs, median and worst J1/J2, diverged runs) with a figure;
    it is an ordinary DataFrame otherwise.
    """
    import pandas as pd  # needed for the result


    records = _listed("records", records)
    if not records:
        raise MreError("sweep needs at least one record")
    level_list: List[Optional[float]] = [None] if levels is None else _listed("levels", levels)
    if not level_list:
        raise MreError("sweep: levels is empty (give None to run the records as they are)")
    for lvl in level_list:
        if lvl is not None and not (isinstance(lvl, (int, float)) and not isinstance(lvl, bool)):
            raise TypeError(f"levels must be numbers (g), got {lvl!r}")
    vs: List[Any] = []
    if controllers is None and variants is None:
        controllers = ["fixed-base", "passive"]
    if controllers is not None:
        vs += [(*v, None) for v in _variants(_listed("controllers", controllers)) or []]
    if variants is not None:
        if not isinstance(variants, Mapping):
            raise TypeError(f"variants must be a dict of labelled variants, got {variants!r}")
        bounds, rest = _bound_variants(variants)
        named = [(*v, None) for v in _variants(rest) or []]
        for pos, label, bound, own in bounds:  # back in the order given
            named.insert(pos, (label, None, own, bound))
        vs += named
    labels = [v[0] for v in vs]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise MreError(f"sweep: configuration label(s) given twice: {', '.join(dup)}")
    samples = int_arg("samples", samples)
    if samples is not None and samples < 1:
        raise MreError(f"samples must be a positive integer, got {samples!r}")
    progress = bool_arg("progress", progress)
    keep_traces = bool_arg("keep_traces", keep_traces)
    threads = int_arg("threads", threads)
    batch_size = int_arg("batch_size", batch_size)
    for name, count in (("threads", threads), ("batch_size", batch_size)):
        if count is not None and count < 1:
            raise MreError(f"{name} must be at least 1, got {count}")
    if settings is not None and not isinstance(settings, Mapping):
        raise TypeError(f"settings must be a dict, got {type(settings).__name__}")

    jobs, ids = _jobs(records, level_list, vs, samples, duration, config, settings, keep_traces)
    n = len(jobs)
    bar = _progress_bar(n, progress)
    try:
        if client is not None:
            workers = max(1, len(client.scheduler_info().get("workers", {})) or 1)
            size = batch_size or max(1, math.ceil(n / (4 * workers)))
            batches = _batches(n, size)
            done = _run_dask(jobs, batches, client, bar)
        else:
            nthreads = threads or os.cpu_count() or 1
            batches = _batches(n, batch_size or 1)
            done = _run_threads(jobs, batches, nthreads, bar)
    finally:
        if bar is not None:
            bar.close()
    rows: List[Dict[str, Any]] = [{} for _ in range(n)]
    for b, idx in enumerate(batches):
        for i, r in zip(idx, done[b]):
            rows[i] = r
    cols = index_columns()
    table: Dict[str, list] = {c: [] for c in ID_COLUMNS + cols + ["diverged_at_s"]}
    results = []
    for (rec, lvl, label, controller, k), r in zip(ids, rows):
        summary = json.loads(r["summary_json"])
        table["record"].append(rec)
        table["level_g"].append(float("nan") if lvl is None else float(lvl))
        table["configuration"].append(label)
        # A bound's controller (clairvoyant-<objective>) is named by its run.
        table["controller"].append(controller if controller is not None else summary["controller"])
        table["sample"].append(-1 if k is None else k)
        table["scale"].append(float(r["scale"]))
        table["pga_g"].append(float(summary["pga_g"]))
        for c, v in zip(cols, r["indices"]):
            table[c].append(float(v))
        d = summary.get("diverged_at_s")
        table["diverged_at_s"].append(float("nan") if d is None else float(d))
        if keep_traces:
            raw = dict(r["trace"])
            raw.pop("summary_json", None)
            raw["controller"] = label
            results.append(SimulationResult(summary=summary, **raw))
    df = sweep_frame_class()(table)
    df["sample"] = df["sample"].astype("int64")
    if keep_traces:
        df["result"] = results
    return df
