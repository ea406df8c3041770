import csv

import pytest

from drake_energy import InputError
from drake_energy.cli import main
from drake_energy.apps.sweep import SweepJob, make_jobs, read_csv, run_job, run_sweep

# Q2's vertical mission M1 is the cheapest free-time solve (about 2 s at 31 knots).
GOAL = (0.0, 0.0, 25.0)


def test_sweep_cli_writes_rows_and_figure(tmp_path, capsys):
    out, fig = tmp_path / "sweep.csv", tmp_path / "sweep.png"
    code = main(["sweep", "--vehicle", "q2", "--goal", *map(str, GOAL), "--param",
                 "max-rotor-speed", "--values", "420", "640", "--knots", "31", "--workers", "2",
                 "--out", str(out), "--figure", str(fig)])
    assert code == 0, capsys.readouterr()
    with open(out, newline="") as f:
        header = next(csv.reader(f))
    for column in ("goal", "param", "value", "energy_J", "tf_s", "status", "solve_time_s"):
        assert column in header
    rows = read_csv(out)
    assert [r["value"] for r in rows] == [420.0, 640.0]
    assert all(r["success"] for r in rows)
    # Fig. 6's trend: at 420 rad/s (hover 389.5) the climb is thrust-limited, slower and
    # dearer; at 640 rad/s the vertical-speed bound limits it instead.
    assert rows[1]["energy_J"] < 0.8 * rows[0]["energy_J"]
    assert rows[1]["tf_s"] < rows[0]["tf_s"] - 1.0
    assert fig.stat().st_size > 10_000


@pytest.mark.fast
def test_a_failed_solve_is_a_row_not_a_crash():
    # 25 m up in at most 1 s with |vz| <= 10 m/s cannot be done.
    job = SweepJob("q2", GOAL, "mass", 3.0, knots=21, tf_min=0.5, tf_max=1.0)
    row = run_job(job)
    assert row["success"] is False and row["status"]
    assert row["goal"] == "0 0 25" and row["value"] == 3.0


@pytest.mark.fast
@pytest.mark.parametrize("kwargs, message", [
    (dict(goals=[GOAL], param="wingspan", values=[1.0]), "unknown sweep parameter 'wingspan'"),
    (dict(goals=[], param="mass", values=[1.0]), "the mission list is empty"),
    (dict(goals=[(-1.0, 0.0, 5.0)], param="mass", values=[3.0]),
     "outside the state bounds of q2: x = -1"),
    (dict(goals=[GOAL], param="max-rotor-speed", values=[-5.0]), "must be positive"),
])
def test_bad_sweeps_fail_before_solving(kwargs, message):
    with pytest.raises(InputError, match=message):
        make_jobs("q2", **kwargs)


def test_dask_cluster_runs_the_same_solves():
    distributed = pytest.importorskip("distributed")
    jobs = make_jobs("q2", [GOAL], "max-rotor-accel", [600.0], knots=31)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        rows = run_sweep(jobs, dask_scheduler=cluster.scheduler_address, progress=False)
    local = run_job(jobs[0])
    assert rows[0]["success"] and rows[0]["energy_J"] == pytest.approx(local["energy_J"],
                                                                       rel=1e-9)


def test_ctrl_c_keeps_the_rows_a_sweep_has(tmp_path):
    import signal
    import subprocess
    import sys
    out = tmp_path / "sweep.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_energy.cli", "sweep", "--vehicle", "q2", "--goal", "0",
         "0", "25", "--goal", "40", "30", "20", "--param", "max-rotor-speed", "--values",
         "450", "500", "550", "600", "640", "700", "--knots", "61", "--workers", "2",
         "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = ""
    while "1/12" not in seen:  # the progress bar: the first row is in
        ch = proc.stderr.read(1)
        assert ch, seen
        seen += ch
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)  # a hang guard (minutes: a loaded machine)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    rows = read_csv(out)
    assert 1 <= len(rows) < 12 and all(r["success"] for r in rows)
