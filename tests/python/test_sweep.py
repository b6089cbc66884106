"""Envelope sweeps from Python: the same pushes as the CLI, whatever the workers."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mstep

CLI = Path(sys.executable).parent / "mstep"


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
    kwargs = dict(headings=0, forces=[10], sim_time=0.1)
    kwargs.update(bad)
    with pytest.raises((ValueError, FileNotFoundError)):
        mstep.sweep(**kwargs)
