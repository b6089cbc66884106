"""Envelope sweeps from Python: the same pushes as the CLI, whatever the workers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mstep

CLI = Path(sys.executable).parent / "mstep"
ROOT = Path(__file__).resolve().parents[2]


def test_sweep_gives_the_envelope_and_every_run(tmp_path):
    kwargs = dict(forces=[0, 90], start_times=0.3, durations=0.4, sim_time=2.0)
    one = mstep.sweep([0, 90], workers=1, out=tmp_path / "py", **kwargs)
    two = mstep.sweep("0,90", workers=2, **kwargs)
    for name in one.runs:
        assert np.array_equal(one.runs[name], two.runs[name], equal_nan=True), name
    assert one.runs["force"].shape == (8,)
    assert set(one.runs["stepping"]) == {0.0, 1.0}
    # The limit is the largest force recovered with every weaker one.
    for i, heading in enumerate(one.headings):
        mine = (one.runs["heading_deg"] == heading) & (one.runs["stepping"] == 1)
        ok = one.runs["recovered"][mine].astype(bool)
        forces = one.runs["force"][mine]
        expected = forces[: np.argmin(ok)] if not ok.all() else forces
        assert (np.nan if expected.size == 0 else expected.max()) == pytest.approx(
            one.stepping_limit[i], nan_ok=True)
    values = one.summary()
    assert values["stepping_runs"] == 4 and values["postural_runs"] == 4
    # The CLI runs the same pushes to the same bytes.
    cli = subprocess.run([str(CLI), "sweep", "--headings", "0,90", "--forces", "0:90:90", "--times",
                          "0.3", "--duration", "0.4", "--sim-time", "2", "--both", "--workers",
                          "2", "--out", str(tmp_path / "cli")], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert (tmp_path / "cli" / "runs.csv").read_bytes() == (tmp_path / "py" / "runs.csv").read_bytes()
    assert one.summary_line in cli.stdout
    # The limits table, from Python and from the CLI alike, and as the CLI prints it.
    table = (tmp_path / "py" / "limits.md").read_text()
    assert table == (tmp_path / "cli" / "limits.md").read_text()
    assert table in cli.stdout and "| heading | stepping | postural balance alone |" in table
    assert (tmp_path / "py" / "envelope.png").stat().st_size > 5000


@pytest.mark.parametrize("bad", [dict(forces="10:0:5"), dict(forces=[100, 50]),
                                 dict(durations=-1.0), dict(workers=0),
                                 dict(robot="/no/robot.yaml")])
def test_bad_sweeps_raise(bad):
    kwargs = dict(headings=0, forces=[10], start_times=0.05, sim_time=0.1)
    kwargs.update(bad)
    with pytest.raises((ValueError, FileNotFoundError)):
        mstep.sweep(**kwargs)


def test_sweeps_and_tuning_on_ray_are_those_on_threads_bit_for_bit(tmp_path, monkeypatch):
    import ray

    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=80 * 1024 * 1024,
             log_to_driver=False)
    try:
        # A relative robot path, from a folder the workers need not share.
        monkeypatch.chdir(Path(mstep.__file__).parent)
        robot = Path("data/models/humanoid56.yaml")
        assert robot.is_file()
        kwargs = dict(forces=[0, 90], start_times=0.3, durations=0.4, sim_time=2.0, robot=robot)
        here = mstep.sweep([0, 90], workers=2, out=tmp_path / "threads", **kwargs)
        # 8 pushes in tasks of 3, 3 and 2, put back in order.
        there = mstep.sweep([0, 90], backend="ray", chunk=3, out=tmp_path / "ray", **kwargs)
        for name in here.runs:
            assert np.array_equal(here.runs[name], there.runs[name], equal_nan=True), name
        assert set(here.runs["recovered"]) == {0.0, 1.0}  # outcomes that could be swapped
        assert here.summary_line == there.summary_line
        for f in ("runs.csv", "envelope.csv", "limits.md", "controller.yaml"):
            assert (tmp_path / "threads" / f).read_bytes() == (tmp_path / "ray" / f).read_bytes(), f
        # The default chunking gives the same.
        default = mstep.sweep([0, 90], backend="ray", **kwargs)
        assert np.array_equal(default.stepping_limit, here.stepping_limit, equal_nan=True)
        # So does mstep sweep --ray, on the cluster RAY_ADDRESS names.
        env = dict(os.environ, RAY_ADDRESS=ray.get_runtime_context().gcs_address)
        cli = subprocess.run([str(CLI), "sweep", "--headings", "0,90", "--forces", "0:90:90",
                              "--times", "0.3", "--duration", "0.4", "--sim-time", "2", "--both",
                              "--robot", str(robot), "--ray", "--out", str(tmp_path / "cli")],
                             capture_output=True, text=True, env=env)
        assert cli.returncode == 0, cli.stderr
        assert "sweep: 8/8 pushes" in cli.stderr  # progress as the tasks finish
        for f in ("runs.csv", "envelope.csv", "limits.md"):
            assert (tmp_path / "cli" / f).read_bytes() == (tmp_path / "ray" / f).read_bytes(), f

        # A user's own controller, judged on Ray as in the process pool.
        grid = dict(headings="0,90", forces="20:60:20", start_times=1.0, sim_time=3.0)
        examples = str(ROOT / "examples")

        def held_by_joint_pd(model, data, robot):  # not module-level: Ray ships it by value
            sys.path.insert(0, examples)
            try:
                from compare_my_controller import joint_pd
            finally:
                sys.path.pop(0)
            return joint_pd(model, data, robot)

        cluster = mstep.sweep_controller(held_by_joint_pd, backend="ray", **grid)
        from test_api import held_by_joint_pd as module_level
        pool = mstep.sweep_controller(module_level, workers=2, **grid)
        assert np.array_equal(pool.runs["recovered"], cluster.runs["recovered"])
        assert np.array_equal(pool.stepping_limit, cluster.stepping_limit, equal_nan=True)

        # mstep.tune with its sweeps on Ray: the same trials and choice, the same files.
        tune_args = dict(candidates=["landing_depth"], speeds=[1.2], start_times=[1.0])
        on_threads = mstep.tune(robot, workers=2, out=tmp_path / "tune_threads", **tune_args)
        on_ray = mstep.tune(robot, backend="ray", out=tmp_path / "tune_ray", **tune_args)
        assert on_ray.trials == on_threads.trials and len(on_ray.trials) == 2
        assert (on_ray.chosen, on_ray.tuning, on_ray.held_out) == (
            on_threads.chosen, on_threads.tuning, on_threads.held_out)
        for f in ("trials.csv", "gains.yaml", "tune.md", "tuning_after/runs.csv",
                  "held_out_before/runs.csv"):
            assert ((tmp_path / "tune_ray" / f).read_bytes()
                    == (tmp_path / "tune_threads" / f).read_bytes()), f

        # Bad input is caught before any task runs, with the threads' message.
        with pytest.raises(FileNotFoundError, match="no/robot.yaml"):
            mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, robot="/no/robot.yaml",
                        backend="ray")
        with pytest.raises(ValueError, match="chunk"):
            mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, backend="ray", chunk=0)
        # Workers on another build would not run the same pushes: refused.
        monkeypatch.setattr(mstep, "__version__", "0.0.0")
        with pytest.raises(RuntimeError, match="a Ray worker runs mstep"):
            mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, backend="ray")
    finally:
        ray.shutdown()


def test_an_unknown_backend_or_a_missing_ray_is_one_clear_error(monkeypatch):
    with pytest.raises(ValueError, match="backend: expected 'threads' or 'ray', got 'dask'"):
        mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, backend="dask")
    with pytest.raises(ValueError, match="tune: backend"):
        mstep.tune("robot.yaml", backend="slurm")
    with pytest.raises(ValueError, match="sweep_controller: backend"):
        mstep.sweep_controller(print, headings=0, forces=[10], backend="mpi")
    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    with pytest.raises(ImportError, match=r"pip install 'mstep\[cluster\]'"):
        mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, backend="ray")


def test_a_ray_address_where_no_cluster_answers_is_refused_at_once(monkeypatch, tmp_path):
    monkeypatch.setenv("RAY_ADDRESS", "127.0.0.1:1")  # nothing listens on port 1
    with pytest.raises(ConnectionError, match="RAY_ADDRESS=127.0.0.1:1: expected a Ray cluster"):
        mstep.sweep(0, [10], start_times=0.05, sim_time=0.1, backend="ray")
    cli = subprocess.run([str(CLI), "sweep", "--forces", "10", "--times", "0.05", "--sim-time",
                          "0.1", "--ray", "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=60)
    assert cli.returncode == 2, cli.stderr
    assert cli.stderr.count("\n") == 1 and "expected a Ray cluster there" in cli.stderr, cli.stderr
