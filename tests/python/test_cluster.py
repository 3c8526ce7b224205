"""rwiv.distributed.sweep on a real cluster: a scheduler and two workers
started as processes (`dask scheduler`, `dask worker`) over TCP, with a bad
point in the grid, streaming to a file, progress, and tables given as paths."""

import csv
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import rwiv

pytest.importorskip("dask.distributed")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster_address():
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    procs = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )
    ]
    try:
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                     "--memory-limit", "0"],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                )
            )
        yield address
    finally:
        # SIGKILL: a worker's graceful shutdown on SIGTERM took 8 s of the
        # suite, and nothing of theirs needs to outlive the tests.
        for p in reversed(procs):
            p.kill()
        for p in procs:
            p.wait(timeout=20)


def _client(address):
    from dask.distributed import Client

    client = Client(address, timeout=60)
    client.wait_for_workers(2, timeout=120)
    return client


def test_a_real_cluster_equals_the_in_process_sweep_with_a_bad_point(cluster_address, tmp_path):
    import rwiv.distributed

    # The second cable's aero table given as a path: read on the client, sent as data.
    table = tmp_path / "aero.csv"
    phi = np.linspace(-180.0, 180.0, 73)
    table.write_text("phi_deg,cl,cd\n" + "".join(f"{a},{0.3 * np.sin(np.radians(2 * a))},{1.2}\n" for a in phi))
    params = [rwiv.Params(cable={"elements": 12}, simulation={"duration_s": 10.0}) for _ in range(2)]
    params[1].cable.tension = 1.3e6
    params[1].aero = str(table)
    speeds = [8.5, 9.0, 30.0, 9.5]  # 30 m/s is outside the rivulet-equilibrium table
    cases = ["none", "passive"]
    seen = []
    with _client(cluster_address) as client:
        got = rwiv.distributed.sweep(
            client, params, speeds, cases, chunk=2, threads=1, retries=1,
            progress=lambda d, n: seen.append((d, n)),
        )
        streamed = rwiv.distributed.sweep(client, params, speeds, cases, chunk=3, out=tmp_path / "s.csv")
    n = len(speeds) * len(cases)
    assert len(got["case"]) == 2 * n
    np.testing.assert_array_equal(got["params_index"], np.repeat([0, 1], n))
    np.testing.assert_array_equal(got["wind_speed_mps"], np.tile(np.repeat(speeds, 2), 2))
    bad = got["wind_speed_mps"] == 30.0
    assert all(s.startswith("error: wind speed 30 m/s is outside") for s in got["status"][bad])
    assert np.all(np.isnan(got["peak_midspan_m"][bad])) and np.all(got["n_rhs"][bad] == -1)
    good = [u for u in speeds if u != 30.0]
    for i, p in enumerate(params):
        expected = rwiv.sweep(p, good, cases, progress=False)
        rows = (got["params_index"] == i) & ~bad
        for k in ("wind_speed_mps", "peak_midspan_m", "steady_midspan_m", "peak_force_n", "n_rhs"):
            np.testing.assert_array_equal(got[k][rows], expected[k], err_msg=k)
        assert list(got["status"][rows]) == ["ok"] * len(expected)
    assert seen[-1] == (2 * n, 2 * n)
    # Streamed: every row once (in completion order), the file renamed into place.
    assert streamed == rwiv.distributed.StreamedSweep(rows=2 * n, ok=2 * n - 4, path=str(tmp_path / "s.csv"))
    assert isinstance(got, rwiv.distributed.ClusterSweepResult) and isinstance(got, rwiv.SweepResult)
    assert got.keys() == ("params_index", *rwiv.SWEEP_COLUMNS)
    rows = list(csv.DictReader((tmp_path / "s.csv").open()))
    assert len(rows) == 2 * n
    key = lambda r: (int(r["params_index"]), float(r["wind_speed_mps"]), r["case"])  # noqa: E731
    by_key = {key(r): r for r in rows}
    for j in range(2 * n):
        k = (int(got["params_index"][j]), float(got["wind_speed_mps"][j]), str(got["case"][j]))
        assert by_key[k]["status"] == got["status"][j]
        if got["status"][j] == "ok":
            assert float(by_key[k]["peak_midspan_m"]) == pytest.approx(got["peak_midspan_m"][j], rel=1e-12)
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_a_thread_count_the_workers_refuse_is_refused_up_front(cluster_address):
    """Issue 23, findings 7 and 11: ``threads=10**6`` used to give every point
    an error row while ``threads=0`` raised; ``retries=-1`` was taken."""
    import rwiv.distributed

    p = [rwiv.Params(cable={"elements": 4}, simulation={"duration_s": 0.5})]
    limit = 4 * (os.cpu_count() or 1)  # the workers run on this machine
    with _client(cluster_address) as client:
        for bad in (0, limit + 1, 10**6):
            with pytest.raises(ValueError, match=f"threads = {bad}"):
                rwiv.distributed.sweep(client, p, [9.0], ["none"], threads=bad)
        with pytest.raises(ValueError, match=rf"must lie in \[1, {limit}\] \(4 x the {limit // 4} cores of the smallest worker\)"):
            rwiv.distributed.sweep(client, p, [9.0], ["none"], threads=limit + 1)
        with pytest.raises(ValueError, match="retries = -1: must be an int >= 0"):
            rwiv.distributed.sweep(client, p, [9.0], ["none"], retries=-1)
        ok = rwiv.distributed.sweep(client, p, [9.0], ["none"], threads=limit)
        assert list(ok.status) == ["ok"]


def test_out_follows_the_cli_s_rules_for_an_output(cluster_address, tmp_path):
    """Issue 23, finding 2: a symlink became a regular file of mode 0600,
    new files were 0600, a device was replaced by a file."""
    import stat

    import rwiv.distributed

    p = [rwiv.Params(cable={"elements": 4}, simulation={"duration_s": 0.5})]
    run = lambda client, out: rwiv.distributed.sweep(client, p, [9.0], ["none"], out=out)
    umask = os.umask(0o022)
    os.umask(umask)
    with _client(cluster_address) as client:
        # A new file: the umask's mode.
        new = tmp_path / "new.csv"
        assert run(client, new).rows == 1
        assert stat.S_IMODE(new.stat().st_mode) == 0o666 & ~umask
        # An existing file keeps its mode; a link is written through.
        target = tmp_path / "target.csv"
        target.write_text("old\n")
        os.chmod(target, 0o640)
        link = tmp_path / "link.csv"
        link.symlink_to(target.name)
        run(client, link)
        assert link.is_symlink() and os.readlink(link) == "target.csv"
        assert target.read_text().startswith("params_index,wind_speed_mps,case,")
        assert stat.S_IMODE(target.stat().st_mode) == 0o640
        # A device is written in place, never replaced; a full one is an error.
        run(client, "/dev/null")
        assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
        with pytest.raises(OSError):
            run(client, "/dev/full")
        assert stat.S_ISCHR(os.stat("/dev/full").st_mode)
        # A missing folder is refused before any work is sent.
        with pytest.raises(FileNotFoundError, match="does not exist"):
            run(client, tmp_path / "nodir" / "x.csv")
        with pytest.raises(IsADirectoryError):
            run(client, tmp_path)
        assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_a_fixed_design_it_cannot_make_is_refused_before_sending(cluster_address):
    """The review of finding 7: a design wind outside the tables made every
    case of every point an error row (none and passive too)."""
    import rwiv.distributed

    p = rwiv.Params(cable={"elements": 4}, simulation={"duration_s": 0.5})
    p.control.design_wind_speed_mps = 30.0
    with _client(cluster_address) as client:
        with pytest.raises(ValueError, match="control.design_wind_speed_mps = 30: the fixed design cannot be made there"):
            rwiv.distributed.sweep(client, [p], [9.0], ["none", "active"])
        # Without the active case the design is not needed.
        ok = rwiv.distributed.sweep(client, [p], [9.0], ["none", "passive"])
        assert list(ok.status) == ["ok", "ok"]


def test_every_case_the_core_runs_runs_on_the_cluster(cluster_address):
    """The cluster takes every case ``rwiv.sweep`` does (the MR damper's
    ``semiactive`` among them), and its rows are the in-process ones."""
    import rwiv.distributed

    assert rwiv.CONTROL_CASES == ("none", "passive", "semiactive", "active", "tuned", "devices")
    p = rwiv.Params(cable={"elements": 12}, simulation={"duration_s": 10.0})
    p.semiactive.law = "passive-on"
    cases = ["none", "semiactive"]
    with _client(cluster_address) as client:
        got = rwiv.distributed.sweep(client, [p], [9.0], cases)
    expected = rwiv.sweep(p, [9.0], cases, progress=False)
    assert list(got["case"]) == cases and list(got["status"]) == ["ok", "ok"]
    for k in ("peak_midspan_m", "steady_midspan_m", "peak_force_n", "n_rhs"):
        np.testing.assert_array_equal(got[k], expected[k], err_msg=k)
    assert got["peak_force_n"][1] > 0.0
