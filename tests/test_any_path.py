"""Paths the paper never drove (sim2d.path_shapes and random ones): the projection is
a distance, the end is the end, stalls are named, and the default tracker meets its
goals on the twin (mean true distance from the centre to the path), each path on one
twin seed, seeds 0-2 in turn across the paths (every tracker on seeds 0-2 of each:
tools/bench_trackers.py)."""
import math
import random

import pytest
from hypothesis import given, settings, strategies as st
from strength import examples

from sorx import paths, scenarios, trackers
from sorx.sim2d import closed_loop, path_shapes as S

SEEDS = (0, 1, 2)


def _pt_seg_dist(seg, x, y):
    """Brute force: the nearest of 2000 points along the segment."""
    best = None
    for k in range(2001):
        px, py, _, _ = seg.at(seg.length * k / 2000)
        d = math.hypot(px - x, py - y)
        best = d if best is None or d < best else best
    return best


# ---- the projection --------------------------------------------------------------------

@settings(max_examples=examples(300))
@given(st.floats(-2.5, 1.5), st.floats(-1.0, 3.0))
def test_distance_is_true_and_never_below_the_lateral(x, y):
    path = S.square()
    proj = paths.Projector(path, window_m=path.length)
    p = proj.peek(x, y, 0.0)
    assert p.distance >= abs(p.cross_track) - 1e-9
    assert abs(p.signed) == pytest.approx(p.distance)
    d_true = min(_pt_seg_dist(seg, x, y) for seg in path.segments)
    assert p.distance == pytest.approx(d_true, abs=2e-3)       # the grid's resolution
    assert paths.nearest(path, x, y)[0] == pytest.approx(d_true, abs=2e-3)


def test_past_a_corner_the_lateral_reads_zero_but_the_distance_does_not():
    path = S.square()                       # up +y to (0, 1), then left
    p = paths.Projector(path).peek(0.0, 1.4, 0.8)
    assert p.cross_track == pytest.approx(0.0, abs=1e-9)
    assert p.distance == pytest.approx(0.4)
    assert p.signed < 0                     # right of the next leg (which goes -x)


def test_progress_is_monotone_and_a_path_that_doubles_back_is_followed_in_order():
    path = S.hairpin(leg_m=1.5, radius_m=0.3)   # the way back passes 0.6 m away
    pr = paths.Projector(path)
    last = 0.0
    # walk the way out, then stand where the way back is nearer than the way out's
    # start: progress must not jump there
    for k in range(16):
        p = pr.project(0.0, 0.1 * k)
        assert p.progress >= last
        last = p.progress
    p = pr.project(-0.45, 0.2)                  # nearer the return leg, far behind
    assert p.progress >= last and p.progress < 1.7


# ---- the end, stalls -------------------------------------------------------------------

def test_the_end_needs_the_end_and_the_paper_rule_remains():
    path = scenarios.line()
    t = trackers.make("horizon", path)
    t.on_pose(0.0, 0.0, 0.0, math.pi / 2)
    assert t.decide(0.0).reason not in trackers.TERMINAL
    # far off to the side, past the end line: missed, and it says so
    t.on_pose(1.0, 0.5, 1.6, math.pi / 2)
    t.projector.progress = path.length      # as if it had come along the path
    d = t.decide(1.0)
    assert d.reason == "missed_end" and d.gait == trackers.STOP
    assert t.decide(1.1).reason == "missed_end"          # for good
    paper = trackers.make("corridor", path, end_rule="paper")
    paper.on_pose(0.0, 0.5, 1.6, math.pi / 2)
    paper.projector.progress = path.length
    assert paper.decide(0.0).reason == "end_reached"     # the paper's rule: the line
    ok = trackers.make("horizon", path)
    ok.on_pose(0.0, 0.05, 1.45, math.pi / 2)
    ok.projector.progress = 1.45
    assert ok.decide(0.0).reason == "end_reached"
    with pytest.raises(ValueError):
        trackers.make("horizon", path, end_rule="near")


def test_no_progress_for_stall_s_is_named_stalled():
    t = trackers.make("pursuit", scenarios.line(), stall_s=5.0)
    for k in range(80):                      # standing still for 8 s
        t.on_pose(0.1 * k, 0.0, 0.0, math.pi / 2)
        d = t.decide(0.1 * k)
    assert d.reason == "stalled" and d.gait == trackers.STOP


def test_an_unwalkable_path_is_refused_at_load(tmp_path):
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    f = tmp_path / "low.csv"
    f.write_text("x_m,y_m,z_m\n0,0,0.120\n0,1,0.120\n")
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(f)])
    assert r.exit_code == 1 and "barely walks" in r.output and "walkable: [121.0" in r.output


# ---- goals on the twin -----------------------------------------------------------------

def _mean(results, key="mean"):
    return sum(r["distance_m"][key] for r in results) / len(results)


def _per_m(results):
    return sum(r["gait_switches"] for r in results) / sum(r["progress_m"] for r in results)


# (scenario, start heading, twin seeds): the line from each heading on one seed, seeds
# 0-2 in turn (the line straight ahead on seed 0 never leaves the corridor: no switch
# on either tracker, nothing to halve), the arc on seeds 0-2
PAPER_RUNS = (("line", 0, (1,)), ("line", 15, (2,)), ("line", -15, (0,)), ("arc", 0, SEEDS))


@pytest.fixture(scope="module")
def paper_runs():
    """The paper's runs with the default tracker and with the paper's rule as its text
    gives it: the corridor tracker with no bound on its return (the tracker's default
    bound, trackers.CORRIDOR_RETURN_RAD, is identified from the paper's d1)."""
    out = {}
    for tracker in ("corridor", trackers.DEFAULT):
        options = {"max_return_rad": float("inf")} if tracker == "corridor" else None
        for scenario, heading, seeds in PAPER_RUNS:
            for seed in seeds:
                r = closed_loop.run(scenario, tracker=tracker, seed=seed,
                                    start_heading_deg=heading, tracker_options=options)
                out.setdefault((scenario, tracker), []).append(r)
    return out


@pytest.mark.xdist_group("paper_runs")   # shares a module fixture
@pytest.mark.parametrize("scenario", ["line", "arc"])
def test_default_tracker_halves_the_corridors_distance_with_no_more_switches(paper_runs,
                                                                           scenario):
    c, h = paper_runs[(scenario, "corridor")], paper_runs[(scenario, trackers.DEFAULT)]
    assert _mean(h) <= 0.5 * _mean(c), (_mean(h), _mean(c))
    assert _per_m(h) <= _per_m(c), (_per_m(h), _per_m(c))
    # each run ends at the end, never 0.3 m off the path (test_tracking.py's
    # every-scenario bounds, on these runs)
    assert all(r["reached_end"] and r["stop_reason"] == "end_reached"
               and r["cross_track_m"]["max_abs"] < 0.3 and r["final_distance_m"] <= 0.15
               for r in h), [(r["stop_reason"], r["cross_track_m"]["max_abs"],
                              r["final_distance_m"]) for r in h]


# each shape on one twin seed, seeds 0-2 in turn down the list; the smooth paths are
# three drawn ones (random_smooth(1), (2), (3)), on seeds 0, 1 and 2
@pytest.mark.parametrize("shape, goal_m, seed", [
    ("square", 0.08, 0), ("zigzag", 0.08, 1), ("figure_eight", 0.03, 2),
    ("smooth", 0.03, None), ("hairpin", None, 1)])
def test_default_tracker_goals_on_paths_it_never_saw(shape, goal_m, seed):
    if shape == "smooth":
        runs = [closed_loop.run(path=S.random_smooth(k), seed=s) for k, s in zip((1, 2, 3), SEEDS)]
    else:
        runs = [closed_loop.run(path=S.SHAPES[shape](), seed=seed)]
    assert all(r["reached_end"] and r["final_distance_m"] <= 0.15 for r in runs), \
        [(r["stop_reason"], r["final_distance_m"]) for r in runs]
    if goal_m is not None:
        assert _mean(runs) <= goal_m, _mean(runs)
    if shape == "square":                    # a flat path: no height peaks to report
        assert all("height_peak_error_mm" not in r for r in runs)


# ---- property: random paths ------------------------------------------------------------

@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10 ** 6), st.sampled_from(["horizon", "pursuit", "corridor"]))
def test_a_run_that_says_it_reached_the_end_is_near_the_end(seed, tracker):
    rng = random.Random(seed)
    if rng.random() < 0.5:
        path = S.random_smooth(seed, n=3, length_m=1.5)
    else:
        path = S.zigzag(leg_m=rng.uniform(0.6, 1.0), angle_deg=rng.uniform(10, 45), legs=2)
    r = closed_loop.run(path=path, tracker=tracker, seed=seed % 3)
    xy = r["_trace"]["xy"]
    ex, ey, _, _ = path.end()
    if r["reached_end"]:
        fx, fy = xy[-1][1], xy[-1][2]
        assert math.hypot(fx - ex, fy - ey) <= 0.15 + 0.01
    else:
        assert r["stop_reason"] in ("missed_end", "stalled", "max_time")
    where = {t: (x, y) for t, x, y, _ in xy}
    for (t, cross, s, z, dist) in r["_trace"]["e"][::10]:
        # the true distance: the whole path's nearest
        assert dist == pytest.approx(paths.nearest(path, *where[t])[0], abs=1e-12)


def test_h2_for_any_path_with_height_steps():
    """(A flat path reports none: the square's runs above.)"""
    r = closed_loop.run(path=S.height_steps(), seed=0)
    assert r["reached_end"] and "height_peak_error_mm" in r
    assert abs(r["height_peak_error_mm"]["mean"]) < 5.0


@settings(max_examples=examples(60))
@given(st.sampled_from(["line", "arc", "square", "figure_eight"]), st.floats(-1, 1),
       st.floats(-0.5, 2), st.floats(-3.1, 3.1), st.floats(0, 1),
       st.sampled_from(["walk", "left", "right"]))
def test_the_planners_prefix_tree_scores_every_plan_as_one_by_one(name, x, y, yaw, frac,
                                                                   gait):
    path = scenarios.SCENARIOS[name]() if name in scenarios.SCENARIOS else S.SHAPES[name]()
    t = trackers.make("horizon", path)
    t.gait = gait
    prog = frac * path.length
    assert t._costs(x, y, yaw, prog) == [_alone(t, p, x, y, yaw, prog) for p in t.plans]


def _alone(t, plan, x, y, yaw, progress):
    """One plan's cost: the planner's walk on a tree of that plan alone."""
    tree = node = {}
    for g in plan:
        node = node.setdefault(g, [[0], {}])[1]
    costs = [None]
    t._walk(tree, x, y, yaw, progress, 0.0, t.gait, 0, len(plan), costs, t._constants())
    return costs[0]


@settings(max_examples=examples(80))
@given(st.sampled_from(["line", "arc", "square", "figure_eight", "zigzag"]), st.floats(-1, 1),
       st.floats(-0.5, 2), st.floats(-3.1, 3.1), st.floats(0, 1),
       st.sampled_from(["walk", "left", "right"]), st.sampled_from([0.0, 1.0, 10.0]))
def test_the_planners_pruned_search_picks_the_plan_a_full_scan_picks(name, x, y, yaw, frac,
                                                                     gait, switch_cost):
    """_best_plan skips subtrees that cannot beat the best plan so far; it must pick
    exactly what a scan of every plan's cost picks (the first of the lowest cost),
    near the path's end too, and with no switch cost (where plans tie most)."""
    path = scenarios.SCENARIOS[name]() if name in scenarios.SCENARIOS else S.SHAPES[name]()
    t = trackers.make("horizon", path, switch_cost=switch_cost)
    t.gait = gait
    prog = frac * path.length
    costs = t._costs(x, y, yaw, prog)
    assert t._best_plan(x, y, yaw, prog) is t.plans[costs.index(min(costs))]


@settings(max_examples=examples(80))
@given(st.sampled_from(["line", "arc", "square", "figure_eight", "zigzag"]), st.floats(-1, 1),
       st.floats(-0.5, 2), st.floats(-3.1, 3.1), st.floats(0.5, 1),
       st.sampled_from(["walk", "left", "right"]))
def test_the_pruning_bound_never_cuts_the_best_plan(name, x, y, yaw, frac, gait):
    """Seeded with the best plan's own cost, the pruned walk must still reach that
    plan (a bound that is not a true lower bound cuts it: most often near the end,
    where the progress still possible is short), and score every plan it reaches as
    the full scan does."""
    path = scenarios.SCENARIOS[name]() if name in scenarios.SCENARIOS else S.SHAPES[name]()
    t = trackers.make("horizon", path)
    t.gait = gait
    prog = frac * path.length
    full = t._costs(x, y, yaw, prog)
    i = full.index(min(full))
    pruned = [None] * len(t.plans)
    t._walk(t._tree, x, y, yaw, prog, 0.0, gait, 0, len(t.plans[0]), pruned,
            t._constants(), [full[i], i])
    assert pruned[i] == full[i]
    assert all(c is None or c == f for c, f in zip(pruned, full))


def test_plans_of_equal_cost_go_to_the_first_in_plan_order_whatever_the_walks_order():
    path = paths.line(0.0, 0.0, 2.0, 0.0, 0.132)      # along +x: left and right mirror
    t = trackers.make("horizon", path, switch_cost=0.0)
    for tree in ({"right": [[1], {}], "left": [[0], {}]},
                 {"left": [[0], {}], "right": [[1], {}]}):
        costs, best = [None, None], [math.inf, -1]
        t._walk(tree, 0.5, 0.0, 0.0, 0.5, 0.0, "walk", 0, 1, costs, t._constants(), best)
        assert costs[0] == costs[1] and best == [costs[0], 0]


def test_a_negative_price_turns_the_pruning_off_and_still_picks_the_scans_plan():
    path = scenarios.line()
    t = trackers.make("horizon", path, switch_cost=-1.0)
    assert not t._prunable()
    costs = t._costs(0.02, 0.3, 1.5, 0.3)
    assert t._best_plan(0.02, 0.3, 1.5, 0.3) is t.plans[costs.index(min(costs))]


# ---- the benchmark's twin profile ------------------------------------------------------

def test_bench_trackers_runs_every_figure_on_the_profile_it_names(monkeypatch):
    """tools/bench_trackers.py --profile NAME: the twin of every run is that profile
    (passed to the pool's workers), each table says which, an unknown name is a
    one-line error; a tracker's options may hold commas."""
    import os
    import subprocess
    import sys
    tools = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools")
    monkeypatch.syspath_prepend(tools)
    import bench_trackers as B
    from sorx.sim2d import params
    from sorx.sim2d.twin import Twin
    monkeypatch.setattr(B, "PROFILE", None)
    assert B.twin_params() is None and "fit_lift (the default twin)" in B.profile_line()
    B._set_profile("first")
    assert B.twin_params() == params.profile("first")
    assert B.profile_line() == "twin profile: first"
    # the twin a run makes from those overrides is that profile's
    tw = Twin(params=B.twin_params())
    assert tw.params["tube_drop_kpa"] == params.profile("first")["tube_drop_kpa"] == 0.0
    assert Twin().params["tube_drop_kpa"] != 0.0
    with B.pool(1) as ex:               # a worker runs on the same profile
        assert ex.submit(B.twin_params).result() == params.profile("first")
    assert B.split_trackers("horizon,horizon+corner@corner.heading_m=0.3,"
                            "corner.inside_m=0,pursuit") == [
        "horizon", "horizon+corner@corner.heading_m=0.3,corner.inside_m=0", "pursuit"]
    r = subprocess.run([sys.executable, os.path.join(tools, "bench_trackers.py"), "--goals",
                        "--profile", "nope"], capture_output=True, text=True)
    assert r.returncode == 2 and "unknown twin profile 'nope'" in r.stderr
    assert "Traceback" not in r.stderr
