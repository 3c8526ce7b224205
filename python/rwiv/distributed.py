"""Parameter grids on a Dask cluster.

A bridge has 100-200 stay cables; a design study is cables x wind speeds x yaw
angles x damper options. :func:`sweep` sends chunks of that grid to Dask
workers (one :func:`rwiv.sweep` per task, parallel inside each worker) and
gathers one table::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")      # or LocalCluster() for one machine
    table = rwiv.distributed.sweep(client, [p1, p2, p3], [8, 9, 10], ["none", "passive"])
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

import numpy as np

import rwiv

def _run_chunk(params: rwiv.Params, index: int, wind_speeds: list[float], cases: list[str]) -> dict[str, Any]:
    r = rwiv.sweep(params, wind_speeds, cases)
    d = {k: r[k] for k in r.keys()}
    d["params_index"] = np.full(len(r), index, dtype=np.int64)
    return d


def sweep(
    client: Any,
    params_list: Sequence[rwiv.Params],
    wind_speeds: Iterable[float],
    cases: Sequence[str] = rwiv.CASES,
    chunk: int = 8,
) -> dict[str, np.ndarray]:
    """Runs every (params, wind speed, case) on the cluster behind ``client``.

    The wind speeds of each ``Params`` are split into chunks of ``chunk``
    speeds; each chunk is one task. Returns the columns of :func:`rwiv.sweep`
    plus ``params_index`` (the position in ``params_list``), ordered by
    params, then wind speed, then case: the same table as running
    :func:`rwiv.sweep` for each ``Params`` in turn.
    """
    if chunk < 1:
        raise ValueError(f"chunk = {chunk}: must be >= 1")
    speeds = [float(u) for u in wind_speeds]
    cases = list(cases)
    for p in params_list:
        p.validate()
    futures = []
    for i, p in enumerate(params_list):
        for start in range(0, len(speeds), chunk):
            futures.append(client.submit(_run_chunk, p, i, speeds[start : start + chunk], cases, pure=False))
    parts = client.gather(futures)
    if not parts:
        return {}
    # The columns are those of rwiv.sweep (and so of the CLI's CSV) plus params_index.
    return {k: np.concatenate([np.asarray(part[k]) for part in parts]) for k in parts[0]}
