"""Parameter grids on a Dask cluster.

A bridge has 100-200 stay cables; a design study is cables x wind speeds x yaw
angles x damper options. :func:`sweep` sends chunks of that grid to Dask
workers (one :func:`rwiv.sweep` per task) and gathers one table, or streams
it to a CSV file::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")      # or LocalCluster() for one machine
    table = rwiv.distributed.sweep(client, [p1, p2, p3], [8, 9, 10], ["none", "passive"])

Every point comes back as a row: one that fails (a wind speed outside the
tables, a divergence, a task lost with its worker after ``retries``) has NaN
figures and says why in ``status``; the others are kept.
"""

from __future__ import annotations

import csv
import os
import pathlib
import secrets
import stat
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

import numpy as np

import rwiv


@dataclass(frozen=True)
class ClusterSweepResult(rwiv.SweepResult):
    """The table of :func:`sweep`: the columns of :class:`rwiv.SweepResult`
    and ``params_index`` (each row's position in ``params_list``)."""

    params_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __getitem__(self, column: str) -> np.ndarray:
        if column == "params_index":
            return self.params_index
        return super().__getitem__(column)

    def keys(self) -> tuple[str, ...]:
        return ("params_index", *rwiv.SWEEP_COLUMNS)

    def __iter__(self) -> Any:
        return iter(self.keys())

    def to_pandas(self) -> Any:
        df = super().to_pandas()
        df.insert(0, "params_index", self.params_index)
        return df


@dataclass(frozen=True)
class StreamedSweep:
    """What :func:`sweep` with ``out=`` returns: the CSV's ``path``, its
    ``rows`` and how many of them are ``ok``."""

    rows: int
    ok: int
    path: str


#: The cases a point can run: core's list (the paper's three, the MR damper,
#: a tuned controller and the configured devices).
_CASES = rwiv.CONTROL_CASES

#: Each column's kind (float, count, flag, text) from core's one schema: what a
#: point that did not run holds there (NaN, -1, False, "").
_KINDS: dict[str, str] = {name: kind for name, kind, _unit in rwiv.SWEEP_SCHEMA}


def _error_rows(
    index: int, wind_speeds: Sequence[float], cases: Sequence[str], why: str, seeds: Sequence[int] | None = None
) -> dict[str, Any]:
    """Rows for points that did not run: each column's placeholder, ``why``
    (one per seed with ``seeds``, as :func:`rwiv.sweep` orders them)."""
    ns = 1 if seeds is None else len(seeds)
    n = len(wind_speeds) * len(cases) * ns
    d: dict[str, Any] = {}
    for col, kind in _KINDS.items():
        if col == "wind_speed_mps":
            d[col] = np.repeat(np.asarray(wind_speeds, dtype=np.float64), len(cases) * ns)
        elif col == "case":
            d[col] = np.array([c for c in cases for _ in range(ns)] * len(wind_speeds), dtype=object)
        elif col == "status":
            d[col] = np.array([why] * n, dtype=object)
        elif kind == "text":
            d[col] = np.array([""] * n, dtype=object)
        elif kind == "count":
            d[col] = np.full(n, -1, dtype=np.int64)
        elif kind == "flag":
            d[col] = np.zeros(n, dtype=bool)
        else:
            d[col] = np.full(n, np.nan)
    d["params_index"] = np.full(n, index, dtype=np.int64)
    if seeds is not None:
        d["seed"] = np.array(list(seeds) * (len(wind_speeds) * len(cases)), dtype=np.int64)
        d["above_fraction"] = np.full(n, np.nan)
    return d


def _run_chunk(
    params: rwiv.Params,
    index: int,
    wind_speeds: list[float],
    cases: list[str],
    threads: int | None,
    seeds: list[int] | None = None,
) -> dict[str, Any]:
    """One task: a sweep over a few wind speeds (every seed of ``seeds`` at
    each); a point that cannot even start (it raised) becomes an error row
    instead of failing the task."""
    try:
        r = rwiv.sweep(params, wind_speeds, cases, threads=threads, progress=False, seeds=seeds)
        d = {k: np.asarray(r[k]) for k in r.keys()}
        if seeds is not None:
            d["seed"] = np.asarray(r.seed, dtype=np.int64)
            d["above_fraction"] = np.asarray(r.above_fraction, dtype=np.float64)
        d["params_index"] = np.full(len(r), index, dtype=np.int64)
        return d
    except (ValueError, RuntimeError, MemoryError) as e:
        if len(wind_speeds) == 1:
            return _error_rows(index, wind_speeds, cases, f"error: {e}", seeds)
        parts = [_run_chunk(params, index, [u], cases, threads, seeds) for u in wind_speeds]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def _as_data(p: rwiv.Params) -> rwiv.Params:
    """A copy whose tables are data, read here once (a path would be opened on
    every worker and must exist there)."""
    q = p.copy()
    for name in ("aero", "rivulet_equilibrium"):
        t = getattr(q, name)
        if isinstance(t, (str, os.PathLike)) and not (isinstance(t, str) and "\n" in t):
            setattr(q, name, rwiv._rwiv.read_input_file(f"{name}: table", t))
    return q


def _check_point(p: rwiv.Params, u: float) -> str | None:
    """What the worker would refuse at wind speed ``u`` (None: nothing)."""
    try:
        rwiv.Model(p, u)
    except (ValueError, MemoryError) as e:
        return f"error: {e}"
    return None


def _reporter(progress: Any, total: int) -> Callable[[int], None] | None:
    if progress is False or (progress is None and not rwiv._interactive()):
        return None
    if callable(progress):
        return lambda done: progress(done, total)
    try:
        bar = rwiv._Bar("rwiv distributed sweep")
    except ImportError:
        if progress is True:
            raise
        return None
    return lambda done: bar(done, total)


def _check_threads(client: Any, threads: int) -> None:
    """The rule of :func:`rwiv.sweep` (``threads`` in [1, 4 x the cores the
    process may use], core's own count), for the smallest worker of the
    cluster, checked before anything is sent: a count every worker would
    refuse used to come back as an error row for every point, while
    ``threads=0`` raised."""
    try:
        limits = list(client.run(rwiv._rwiv.max_threads).values())
    except Exception:  # no workers yet (an adaptive cluster): this machine's rule
        limits = []
    where = "the smallest worker"
    if not limits:
        limits, where = [rwiv._rwiv.max_threads()], "this machine"
    limit = min(limits)
    if threads > limit:
        raise ValueError(f"threads = {threads}: must lie in [1, {limit}] (4 x the {limit // 4} cores of {where})")


def _check_fixed_design(params: rwiv.Params, cases: Sequence[str]) -> None:
    """A design fixed at ``control.design_wind_speed_mps`` is made once here:
    one it cannot make is refused before anything is sent (each worker's
    sweep would refuse it, and every case of every point would fail)."""
    u = params.control.design_wind_speed_mps
    active = "active" in cases or ("devices" in cases and any(d.get("kind") == "active" for d in params.devices))
    if u is None or not active:
        return
    try:
        rwiv.design_controller(params, u)
    except (ValueError, ArithmeticError) as e:
        raise ValueError(f"control.design_wind_speed_mps = {u:g}: the fixed design cannot be made there: {e}") from e


def _submit(client, prepared, speeds, cases, chunk, threads, retries, parts, futures, seeds=None) -> None:
    """Sends a task per chunk of good speeds; a point refused on the client is
    an error row in ``parts``."""
    for i, p in enumerate(prepared):
        good = []
        for k, u in enumerate(speeds):
            why = _check_point(p, u)
            if why is None:
                good.append((k, u))
            else:
                parts[(i, k)] = _error_rows(i, [u], cases, why, seeds)
        for start in range(0, len(good), chunk):
            block = good[start : start + chunk]
            f = client.submit(
                _run_chunk, p, i, [u for _, u in block], cases, threads, seeds, pure=False, retries=retries
            )
            futures[f] = (i, block)


def sweep(
    client: Any,
    params_list: Sequence[rwiv.Params],
    wind_speeds: Iterable[float],
    cases: Sequence[str] = rwiv.CASES,
    chunk: int = 8,
    threads: int | None = 1,
    retries: int = 1,
    progress: Any = None,
    out: str | os.PathLike[str] | None = None,
    seeds: int | Sequence[int] | None = None,
) -> ClusterSweepResult | StreamedSweep:
    """Runs every (params, wind speed, case) on the cluster behind ``client``.

    The wind speeds of each ``Params`` are split into chunks of ``chunk``
    speeds; each chunk is one task running :func:`rwiv.sweep` with ``threads``
    compute threads (default 1: a worker started with ``--nthreads k`` then
    runs k tasks at once on k cores, not k x cores threads). Failed tasks are
    retried ``retries`` times. Points are checked on the client first (the
    parameters, the wind speed against the tables): a bad point is an error
    row and is never sent. Tables given as paths are read once, here.
    ``progress`` as in :func:`rwiv.sweep`, counted in points as tasks finish.

    Returns the columns of :func:`rwiv.sweep` plus ``params_index`` (the
    position in ``params_list``), ordered by params, then wind speed, then
    case: the same table as running :func:`rwiv.sweep` for each ``Params`` in
    turn, with failed points as rows. With ``out``, rows are instead written to
    that CSV as tasks finish (in completion order, so memory stays bounded),
    the file is renamed into place when every row is in, and the return value
    is a :class:`StreamedSweep` (``rows``, ``ok``, ``path``).

    ``seeds`` (a turbulent wind, as in :func:`rwiv.sweep`: a count or the
    seeds) multiplies the points as the wind speeds do: each task runs every
    seed of its wind speeds, and every row carries ``seed`` and
    ``above_fraction`` (also in the streamed CSV).
    """
    from dask.distributed import as_completed

    if chunk < 1:
        raise ValueError(f"chunk = {chunk}: must be >= 1")
    if threads is not None and not (isinstance(threads, int) and threads >= 1):
        raise ValueError(f"threads = {threads!r}: must be an int >= 1 or None")
    if threads is not None:
        _check_threads(client, threads)
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise ValueError(f"retries = {retries!r}: must be an int >= 0")
    speeds = [float(u) for u in wind_speeds]
    cases = list(cases)
    for c in cases:
        if c not in _CASES:
            raise ValueError(f"unknown control case {c!r}: expected one of {', '.join(_CASES)}")
    seed_lists = [rwiv._seed_list(p, seeds) for p in params_list]
    if seeds is not None:
        for k, p in enumerate(params_list):
            t = p.turbulence
            if not (t.intensity_u > 0 or (t.intensity_w if t.intensity_w is not None else 0.5 * t.intensity_u) > 0):
                raise ValueError(
                    f"seeds: params_list[{k}] has no turbulent wind: set turbulence.intensity_u above 0"
                )
    if seeds is not None and len({tuple(x) for x in seed_lists}) > 1:
        raise ValueError("seeds as a count needs the same turbulence.seed in every Params: give the seeds as a list")
    seed_list = seed_lists[0] if seed_lists else None
    prepared = []
    for p in params_list:
        p.validate()
        q = _as_data(p)
        _check_fixed_design(q, cases)
        prepared.append(q)
    total = len(prepared) * len(speeds) * len(cases) * (1 if seed_list is None else len(seed_list))
    report = _reporter(progress, total)
    parts: dict[tuple[int, int], dict[str, Any]] = {}
    futures = {}
    # The output is opened (and so checked) before any work is sent.
    writer = _Stream(out, seeded=seed_list is not None) if out is not None else None
    try:
        _submit(client, prepared, speeds, cases, chunk, threads, retries, parts, futures, seed_list)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    done = sum(len(v["case"]) for v in parts.values())
    try:
        if writer is not None:
            for v in parts.values():
                writer.write(v)
        if report is not None:
            report(done)
        for f in as_completed(list(futures)):
            i, block = futures[f]
            try:
                d = f.result()
            except Exception as e:  # a task lost after its retries: its points fail, the rest stay
                d = _error_rows(
                    i, [u for _, u in block], cases, f"error: task failed: {type(e).__name__}: {e}", seed_list
                )
            f.release()
            if writer is not None:
                writer.write(d)
            else:
                # One part per wind speed, so that points refused on the
                # client fall in place between them.
                nc = len(cases) * (1 if seed_list is None else len(seed_list))
                for j, (k, _) in enumerate(block):
                    parts[(i, k)] = {c: np.asarray(v)[j * nc : (j + 1) * nc] for c, v in d.items()}
            done += len(d["case"])
            if report is not None:
                report(done)
        if writer is not None:
            return writer.finish()
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    if not parts:
        return _table({c: [] for c in ("params_index", *rwiv.SWEEP_COLUMNS)})
    ordered = [parts[key] for key in sorted(parts)]
    return _table({k: np.concatenate([np.asarray(part[k]) for part in ordered]) for k in ordered[0]})


def _table(columns: dict[str, Any]) -> ClusterSweepResult:
    """The columns as a typed table (text columns as object arrays, as
    :func:`rwiv.sweep` gives them; counters int64)."""
    out: dict[str, Any] = {}
    for name, kind, _unit in rwiv.SWEEP_SCHEMA:
        v = columns[name]
        out[name] = np.asarray(
            v, dtype={"text": object, "count": np.int64, "flag": bool, "float": np.float64}[kind]
        )
    if "seed" in columns:
        out["seed"] = np.asarray(columns["seed"], dtype=np.int64)
        out["above_fraction"] = np.asarray(columns["above_fraction"], dtype=np.float64)
    return ClusterSweepResult(**out, params_index=np.asarray(columns["params_index"], dtype=np.int64))


class _Stream:
    """Rows streamed to ``out`` by the CLI's rules for an output: a symbolic
    link is written through (the link stays, its target gets the rows); a
    regular file is replaced atomically by a temporary next to it, renamed
    into place at the end (whole or absent), keeping the mode of the file it
    replaces, or the umask's mode for a new one; a device or FIFO
    (``/dev/null``, ``/dev/full``) is written in place, never replaced by a
    file; a folder is refused."""

    def __init__(self, out: str | os.PathLike[str], seeded: bool = False):
        self.path = pathlib.Path(out)
        target = pathlib.Path(os.path.realpath(self.path))
        self.target = target
        if target.is_dir():
            raise IsADirectoryError(f"out = {str(out)!r} is a folder, not a file")
        exists = target.exists()
        if exists and not target.is_file():
            self.tmp = None
            self.file = open(target, "w", newline="")
        else:
            folder = target.parent
            if not folder.is_dir():
                raise FileNotFoundError(f"out = {str(out)!r}: the folder {str(folder)!r} does not exist")
            # Created 0o666 less the umask by the kernel (no umask read, which
            # would race with other threads); an existing file's mode is kept.
            tmp = folder / f".{target.name[:64]}.{os.getpid()}.{secrets.token_hex(4)}.tmp"
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            if exists:
                os.chmod(tmp, stat.S_IMODE(target.stat().st_mode))
            self.tmp = tmp
            self.file = os.fdopen(fd, "w", newline="")
        self.columns = ["params_index", *rwiv.SWEEP_COLUMNS, *(("seed", "above_fraction") if seeded else ())]
        self.csv = csv.writer(self.file)
        self.csv.writerow(self.columns)
        self.rows = 0
        self.ok = 0

    def write(self, d: dict[str, Any]) -> None:
        n = len(d["case"])
        for r in range(n):
            row = []
            ran = d["status"][r] == "ok"
            for c in self.columns:
                v, kind = d[c][r], _KINDS.get(c, "float" if c == "above_fraction" else None)
                # The CLI's CSV: an empty cell where a point did not run.
                if kind == "float" and np.isnan(v):
                    v = ""
                elif kind == "count" and int(v) < 0:
                    v = ""
                elif kind == "flag":
                    v = ("true" if v else "false") if ran else ""
                row.append(v)
            self.csv.writerow(row)
        self.rows += n
        self.ok += int(np.sum(np.asarray(d["status"]) == "ok"))
        self.file.flush()

    def finish(self) -> StreamedSweep:
        self.file.close()  # a full device raises here (ENOSPC): not a success
        if self.tmp is not None:
            os.replace(self.tmp, self.target)
        return StreamedSweep(rows=self.rows, ok=self.ok, path=str(self.path))

    def abandon(self) -> None:
        try:
            self.file.close()
        except OSError:
            pass
        if self.tmp is not None:
            self.tmp.unlink(missing_ok=True)



def _bridge_chunk(text: str, name: str, params: rwiv.Params, ids: list[str], kwargs: dict[str, Any]) -> dict[str, Any]:
    """One task: a few cables of the table."""
    r = rwiv.bridge(text, params, ids=ids, progress=False, **kwargs)
    return {"columns": r.columns, "text": sorted(r.text_columns), "rows": r.rows, "notes": r.notes, "assessments": r.assessments}


def bridge(client: Any, cables: Any, params: rwiv.Params | None = None, chunk: int = 4, **kwargs: Any) -> rwiv.BridgeResult:
    """:func:`rwiv.bridge` on a Dask cluster: the table's cables in chunks of
    ``chunk``, one task each; the rows come back in the table's order, the
    same as one machine's. ``kwargs`` are :func:`rwiv.bridge`'s options."""
    text, name = rwiv._cables_text(cables)
    params = rwiv.Params() if params is None else params
    # The whole table is checked here, before any task is sent (a cheap call:
    # one cable, no wind speeds to scan beyond the two given).
    first = rwiv.bridge(text, params, ids=[], progress=False, **kwargs)
    ids = [str(i) for i in _table_ids(text, name, params)]
    if chunk < 1:
        raise ValueError(f"chunk = {chunk}: must be >= 1")
    futures = [client.submit(_bridge_chunk, text, name, params, ids[k : k + chunk], kwargs, pure=False) for k in range(0, len(ids), chunk)]
    parts = client.gather(futures)
    return rwiv.BridgeResult(
        columns=first.columns,
        text_columns=first.text_columns,
        rows=tuple(r for p in parts for r in p["rows"]),
        notes=first.notes,
        assessments=tuple(a for p in parts for a in p["assessments"]),
    )


def _table_ids(text: str, name: str, params: rwiv.Params) -> list[str]:
    """The cables' ids in table order, as the core parser reads them."""
    import json

    return [c["id"] for c in json.loads(rwiv._rwiv.bridge_cables(text, name))]
