"""The peer benchmark's ratio: at each accuracy a peer reaches, its fastest run reaching it
against ours' fastest (workflows.benchmarks.peer_benchmark.speedups)."""

from __future__ import annotations

import pytest

from workflows.benchmarks.peer_benchmark import speedups


def _run(config, wall, error, ended="pole_below_base"):
    return {"config": config, "path_wall_s": wall, "ended": ended, "error_p_cr_kPa": error}


def test_the_peers_fastest_run_at_an_accuracy_may_be_another_configuration():
    """A peer's loose Newton tolerance at a coarse step reaches the accuracy of its tight one
    (the sampling limits both) in less time: that run, not the tight one, is the peer's fastest
    at that accuracy; a failed run counts for nothing, and ours only where it is as accurate."""
    ours = [_run("defaults", 0.40, 1e-11), _run("sketch", 0.10, 3e-3)]
    peer = [_run("h = 3.2", 0.50, 2e-3), _run("h = 3.2, Newton 0.01", 0.30, 2e-3),
            _run("h = 1.6", 0.90, 7e-4), _run("h = 6.4", 0.05, 1e-2, ended="failed")]
    by_config = {x["peer_config"]: x for x in speedups(ours, peer, "p_cr_kPa")}
    assert "h = 6.4" not in by_config
    coarse = by_config["h = 3.2"]
    assert coarse["peer_fastest_s"] == 0.30           # the loose-tolerance run
    assert coarse["ours_fastest_s"] == 0.40           # the sketch (3e-3) does not reach 2e-3
    assert coarse["ratio_peer_over_ours"] == pytest.approx(0.75)
    assert by_config["h = 1.6"]["ratio_peer_over_ours"] == pytest.approx(0.90 / 0.40)


def test_one_line_style_per_newton_tolerance_for_every_panel():
    """peer_front's styles come from every row, not from one solver's runs on one dome: a peer
    whose runs at the tightest tolerance all failed still draws its looser ones dashed and dotted,
    as the legend says; ours (no tolerance column) take no style."""
    from workflows.figures.peer_front import line_styles

    rows = [{"solver": "ours", "newton_tolerance": ""}, {"newton_tolerance": 1e-2}, {"newton_tolerance": 1e-5},
            {"newton_tolerance": 1e-3}, {"newton_tolerance": 1e-2}, {"newton_tolerance": 0.05}]
    assert line_styles(rows) == {1e-5: "-", 1e-3: "--", 1e-2: ":", 0.05: ":"}
    assert line_styles([r for r in rows if r["newton_tolerance"] != 1e-5][1:]) == {1e-3: "-", 1e-2: "--", 0.05: ":"}


def test_the_peers_steps_double_past_the_grid_until_one_fails():
    """Every fixed step that works: beyond the grid's largest step the peer is run at twice the
    step while its last step completed the path, so the first failing step is tried and nothing
    beyond it; a grid whose largest step already failed is not extended; the doubling ends at
    the limit for a peer that never fails."""
    from workflows.benchmarks.peer_benchmark import steps_beyond

    ran = []

    def completes_up_to(h_max):
        def run(h):
            ran.append(h)
            return h <= h_max
        return run

    assert steps_beyond(3.2, True, completes_up_to(12.8)) == [6.4, 12.8, 25.6]
    assert ran == [6.4, 12.8, 25.6]
    assert steps_beyond(3.2, False, completes_up_to(1e9)) == []
    assert steps_beyond(3.2, True, completes_up_to(1e9), limit=30.0) == [6.4, 12.8, 25.6]


def test_the_traced_paths_drawn_are_ours_at_defaults_and_the_peers_at_h_1_6_tightest():
    """The first row of peer_front reads its paths by their columns (solver, config, h, Newton
    tolerance): ours at the defaults, each peer at h = 1.6 and its tightest tolerance."""
    from workflows.figures.peer_front import _traced

    def pts(solver, config, h, tol, n):
        return [{"case": "B22", "solver": solver, "config": config, "h": h, "newton_tolerance": tol, "step": i}
                for i in range(n)]

    paths = (pts("ours", "defaults", "", "", 3) + pts("ours", "sketch", "", "", 2)
             + pts("PETSc SNESNEWTONAL", "h = 1.6, Newton 0.01", 1.6, 1e-2, 4)
             + pts("PETSc SNESNEWTONAL", "h = 1.6", 1.6, 1e-5, 5)
             + pts("PETSc SNESNEWTONAL", "h = 3.2", 3.2, 1e-5, 6))
    assert [p["config"] for p in _traced(paths, "B22", "ours")] == ["defaults"] * 3
    assert [p["config"] for p in _traced(paths, "B22", "PETSc SNESNEWTONAL")] == ["h = 1.6"] * 5
    assert _traced(paths, "B18", "ours") == []
