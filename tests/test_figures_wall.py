"""make figures' timing record (workflows.benchmarks.figures_wall): the concurrency profile adds
up to the wall time and counts overlapping steps exactly; malformed step files are refused."""

from __future__ import annotations

import pytest

from parameters import ParameterError
from workflows.benchmarks.figures_wall import concurrency, read_steps, summarise


def _step(what, start, end):
    return {"what": what, "seconds": end - start, "start": start, "end": end}


def test_concurrency_of_overlapping_steps():
    # a: 0-10, b: 2-6, c: 8-12, then nothing until the end at 15
    steps = [_step("a", 100.0, 110.0), _step("b", 102.0, 106.0), _step("c", 108.0, 112.0)]
    profile = concurrency(steps, 100.0, 115.0)
    assert profile == {0: 3.0, 1: 6.0, 2: 6.0}
    assert sum(profile.values()) == pytest.approx(15.0)
    s = summarise(steps, 100.0, 115.0, 3, "-j2")
    # step time over wall: the mean number running
    assert s["mean_steps_running"] == pytest.approx(18.0 / 15.0, abs=0.01)
    assert [x["what"] for x in s["largest_steps"]] == ["a", "b", "c"]
    assert s["met"] is True


def test_old_or_broken_times_file_is_refused(tmp_path):
    old = tmp_path / "make-steps.times"
    old.write_text("12.5\tworkflows.unfolding --quiet\n")       # the two-column format before start/end
    with pytest.raises(ParameterError, match="times"):
        read_steps(old)
    ok = tmp_path / "ok.times"
    ok.write_text("2.0\tworkflows.x\t10.0\t12.0\n")
    assert read_steps(ok) == [_step("workflows.x", 10.0, 12.0)]
