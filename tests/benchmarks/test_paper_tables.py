"""Reduced versions of the paper-table experiments (benchmarks/paper_tables.py): their qualitative results."""
from __future__ import annotations

import numpy as np
import pytest

import planner
from tests._benchmarks import load_benchmark


@pytest.fixture(scope="module")
def tables():  # type: ignore[no-untyped-def]
    return load_benchmark("paper_tables")


def test_table1_conventional_eight_way_cuts_corners_the_improved_does_not(tables) -> None:  # type: ignore[no-untyped-def]
    four, eight, safe = tables.table1(runs=1)
    assert eight.corner_cuts > 0 and safe.corner_cuts == 0 and four.corner_cuts == 0
    assert eight.length_cells < safe.length_cells < four.length_cells
    assert four.length_cells == pytest.approx(28.0) and eight.length_cells == pytest.approx(8 + 10 * 2 ** 0.5)


def test_corner_cut_count_is_the_diagonal_steps_past_a_blocked_corner(tables) -> None:  # type: ignore[no-untyped-def]
    blocked = np.zeros((3, 3), bool)
    blocked[0, 1] = True
    assert tables.corner_cuts(blocked, np.array([[0, 0], [1, 1], [2, 2]])) == 1
    assert tables.corner_cuts(blocked, np.array([[1, 0], [1, 1], [2, 2]])) == 0


def test_table2_smoothing_never_increases_length_or_turns(tables) -> None:  # type: ignore[no-untyped-def]
    raw, all_nodes, inflection = tables.table2(runs=1)
    for smoothed in (all_nodes, inflection):
        assert smoothed.length_cells <= raw.length_cells + 1e-9
        assert smoothed.inflections <= raw.inflections
        assert smoothed.turn_deg <= raw.turn_deg + 1e-9
        assert smoothed.los_checks > 0


def test_table3_cross_search_keeps_its_nodes_feasible_and_inflation_plans(tables) -> None:  # type: ignore[no-untyped-def]
    layout = tables.layout_of_cells(tables.parse_map(tables.MAP_T4)[::-1])
    rows = tables.table3(layout, tables.T4_START_XY, tables.T4_GOAL_XY, cell_m=1.0, arm_cells=1,
                          rasterisation="centre")
    cross, inflated_raw, inflated_smooth = rows
    assert cross.visited > 0 and inflated_raw.visited > 0
    assert inflated_smooth.length_m <= inflated_raw.length_m + 1e-9
    assert inflated_smooth.inflections <= inflated_raw.inflections


def test_table4_two_cells_of_safety_give_no_path(tables) -> None:  # type: ignore[no-untyped-def]
    rows = tables.table4(runs=1)
    by_safety = {r.safety_cells: r for r in rows}
    assert by_safety[2.0].length_cells is None
    assert by_safety[2.0].max_safety_cells is not None and 1.0 <= by_safety[2.0].max_safety_cells < 2.0
    lengths = [by_safety[s].length_cells for s in (0.0, 0.6, 1.0)]
    assert all(v is not None for v in lengths)
    assert lengths[0] <= lengths[1] <= lengths[2]  # more safety, longer route


def test_planning_effort_grows_with_cell_count(tables) -> None:  # type: ignore[no-untyped-def]
    from cad_import import load_layout

    layout = load_layout(tables.ROOT / "warehouse_cad" / "warehouse.dxf")
    dock = tuple(layout.docks["DOCK-A"][:2])
    goal = tuple(layout.probes["P-007"])
    expanded = []
    for cell in (0.30, 0.20, 0.10):
        grid = planner.OccupancyGrid.from_layout(layout, cell, clearance_m=0.45)
        result = planner.plan(grid, dock, goal, snap=True)
        expanded.append(result.expanded)
    assert expanded[0] < expanded[1] < expanded[2]


def test_svg_map_is_well_formed(tables) -> None:  # type: ignore[no-untyped-def]
    import xml.etree.ElementTree as ET

    blocked = tables.parse_map(tables.MAP_T1)
    svg = tables.grid_svg(blocked, [("p", "#000", np.array([[0.5, 0.5], [3.5, 2.5]]))], title="t")
    root = ET.fromstring(svg)
    assert root.tag.endswith("svg") and len(root.findall("{http://www.w3.org/2000/svg}rect")) == blocked.sum() + 2


# ----------------------------------------------------------------------------------------------- the sentences
# Synthetic data: each computed sentence must flip when the data flips.

def _spread(tables, *values):  # type: ignore[no-untyped-def]
    return tables.Spread(tuple(float(v) for v in values))


def test_direction_is_claimed_only_when_the_ranges_do_not_overlap(tables) -> None:  # type: ignore[no-untyped-def]
    slow, fast, noisy = _spread(tables, 10, 11, 12), _spread(tables, 5, 6, 7), _spread(tables, 6, 9, 13)
    assert tables.direction(slow, fast) == 1 and tables.direction(fast, slow) == -1
    assert tables.direction(noisy, fast) == 0 and tables.direction(slow, noisy) == 0
    assert tables.ratio_range(slow, fast) == (10 / 7, 12 / 5)


def _t1(tables, safe_times, four_times=(30e-6, 31e-6, 32e-6)):  # type: ignore[no-untyped-def]
    cells = np.zeros((2, 2), dtype=np.int64)
    four = tables.T1Row("Four-way A*", 28.0, _spread(tables, *four_times), 29, 0, cells)
    eight = tables.T1Row("Eight-way A* (conventional)", 22.14, _spread(tables, *four_times), 19, 2, cells)
    safe = tables.T1Row("Improved eight-way A*", 25.07, _spread(tables, *safe_times), 98, 0, cells)
    return tables.t1_text(four, eight, safe, 286)


def test_t1_pairs_the_papers_12_53_percent_with_its_derived_row_and_states_the_time_claim(tables) -> None:  # type: ignore[no-untyped-def]
    text = _t1(tables, (10e-6, 11e-6, 12e-6))
    assert "24.49" in text and "-12.53 %" in text and "-16.75 %" in text and "-46.9 %" in text
    assert "10.5 % shorter than four-way" in text
    assert "**Agrees:** the paper's other table-1 claim" in text  # faster, ranges apart
    assert "**Differs:** the paper's other table-1 claim" in _t1(tables, (50e-6, 51e-6, 52e-6))
    assert "**Not measurable here:**" in _t1(tables, (29e-6, 31e-6, 40e-6))  # overlapping ranges: no direction
    assert "**Differs:** the improved eight-way search does the most work" in text


def _t3(tables, cross_len, cross_clear, smooth_len=204.61, raw_clear=0.465):  # type: ignore[no-untyped-def]
    xy = np.zeros((2, 2))
    cross = tables.T3Row("cross", cross_len * 0.3, cross_len, 21, 4134, cross_clear, xy)
    raw = tables.T3Row("raw", 213.58 * 0.3, 213.58, 16, 4240, raw_clear, xy)
    smooth = tables.T3Row("smoothed", smooth_len * 0.3, smooth_len, 8, 4240, raw_clear, xy)
    return tables.t3_text(cross, raw, smooth, cell_m=0.30)


def test_t3_compares_29_with_the_smoothed_route_and_decides_the_clearance_with_a_tolerance(tables) -> None:  # type: ignore[no-untyped-def]
    text = _t3(tables, 211.24, 0.460)
    assert "[29] is +3.2 % longer than our smoothed route" in text and "**Agrees:** path length" in text
    assert "**Differs:** path length" in _t3(tables, 200.0, 0.460)
    assert "within the tolerance: **not shown**" in text  # 0.460 vs 0.465 m: 5 mm < 0.1 cell = 0.03 m
    assert "closer, beyond the tolerance: **agrees**" in _t3(tables, 211.24, 0.40)
    assert "more, beyond the tolerance: **differs**" in _t3(tables, 211.24, 0.55)
    assert "**Differs:** the inflation method does not visit fewer cells" in text


def _t4(tables, turns06, times06=(600e-6, 610e-6, 620e-6)):  # type: ignore[no-untyped-def]
    rows = [tables.T4Row(0.0, 28.99, 2, 4, 71, _spread(tables, 630e-6, 640e-6, 650e-6), None, None),
            tables.T4Row(0.6, 32.48, turns06, 5, 74, _spread(tables, *times06), None, None),
            tables.T4Row(2.0, None, None, None, None, None, 1.5, None)]
    return tables.t4_text(rows)


def test_t4_states_the_papers_headline_against_ours(tables) -> None:  # type: ignore[no-untyped-def]
    text = _t4(tables, 3)
    assert "**Differs:** the paper's headline for 0.6 cell of safety: inflection points -50.0 % (4 -> 2); ours 2 -> 3 (+50 %)" in text
    assert "**Agrees:** the paper's headline" in _t4(tables, 1)
    assert "planning time falls" in text  # 600-620 below 630-650 µs
    assert "no direction is claimed" in _t4(tables, 3, (600e-6, 640e-6, 700e-6))
    assert "at 2 cells there is no path (the largest safety that connects: 1.50 cells" in text


def _t5(tables, turns15, t15=(0.30e-3, 0.31e-3, 0.33e-3)):  # type: ignore[no-untyped-def]
    route = tables.T5Route("x", 0.34, None, None, None, None, None, None)
    t0 = tables.T5Timing(0.0, 0.34, _spread(tables, 0.26e-3, 0.27e-3, 0.31e-3), 42, route)
    t15_ = tables.T5Timing(0.15, 0.49, _spread(tables, *t15), 42, route)
    return tables.t5_text(tables.Medians(37.28, 4.5, 880), tables.Medians(38.70, turns15, 1196), t0, t15_, 42)


def test_t5_flags_turns_rising_with_safety_and_timing_noise(tables) -> None:  # type: ignore[no-untyped-def]
    text = _t5(tables, 6.0)
    assert "**Differs:** the inflection points rise (4.5 -> 6.0" in text
    assert "**Agrees:** the inflection points fall (4.5 -> 3.0" in _t5(tables, 3.0)
    assert "**Noise:**" in text and "no direction is claimed" in text  # ranges 0.26-0.31 and 0.30-0.33 overlap
    assert "per pass) rises (" in _t5(tables, 6.0, (0.40e-3, 0.41e-3, 0.42e-3))
    assert "**Differs:** Against the paper's -45.5 %" in _t5(tables, 6.0, (0.40e-3, 0.41e-3, 0.42e-3))
    assert "**Agrees:** Against the paper's -45.5 % (from its table, 0.4976 -> 0.2711 s; its text says -44.91 %), our planning time" in _t5(tables, 6.0, (0.10e-3, 0.11e-3, 0.12e-3))


def test_t5_passage_says_whether_each_route_passes_the_gap(tables) -> None:  # type: ignore[no-untyped-def]
    def route(length, turns, passage, clear, clearance=0.0):  # type: ignore[no-untyped-def]
        return tables.T5Route("r", clearance, length, turns, 100, None, clear, passage)

    point = route(21.1, 6, 0.05, 0.165)
    text = tables.t5_passage_text(point, route(75.4, 7, 9.0, 0.5, 0.34), route(76.5, 4, 9.0, 0.6, 0.49),
                                  narrow="P-038", width_m=0.6, half_width_m=0.3)
    assert "our route passes the passage" in text and "the robot cannot drive it" in text
    assert "takes the detour" in text and "**Agrees:** fewer turns with safety" in text
    assert "cannot pass the passage (0.60 m < 2 x 0.34 m)" in text
    assert "**Differs:** the paper's fewer visited cells with safety (7807 -> 6034, -22.7 %): ours 100 -> 100" in text
    timed = tables.T5Route("r", 0.49, 76.5, 4, 90, _spread(tables, 2.4e-3, 2.6e-3, 3.4e-3), 0.6, 9.0)
    quick = tables.T5Route("r", 0.0, 21.1, 6, 100, _spread(tables, 0.16e-3, 0.17e-3, 0.19e-3), 0.165, 0.05)
    text = tables.t5_passage_text(quick, route(75.4, 7, 9.0, 0.5, 0.34), timed, narrow="P-038", width_m=0.6,
                                  half_width_m=0.3)
    assert "**Agrees:** the paper's fewer visited cells with safety" in text and "ours 100 -> 90" in text
    assert "the planning time without inflation -> safety 15 cm" in text and "0.4976 -> 0.2711 s, falling" in text
    text = tables.t5_passage_text(point, route(21.5, 6, 0.1, 0.3, 0.29), route(76.5, 8, 9.0, 0.6, 0.49),
                                  narrow="P-038", width_m=0.6, half_width_m=0.3)
    assert "**Differs:** not fewer turns with safety" in text and ", the route passes the passage" in text


def _t6(tables, fine_times):  # type: ignore[no-untyped-def]
    coarse = {"cell_m": 0.30, "rows": 135, "cols": 151, "time": _spread(tables, 0.40e-3, 0.43e-3, 0.45e-3)}
    fine = {"cell_m": 0.05, "rows": 810, "cols": 905, "time": _spread(tables, *fine_times)}
    return tables.t6_text([coarse, fine])


def test_t6_claims_faster_than_linear_only_outside_the_range(tables) -> None:  # type: ignore[no-untyped-def]
    cells_ratio = 810 * 905 / (135 * 151)  # 36x
    assert "faster than linear" in _t6(tables, [0.45e-3 * cells_ratio * 1.5] * 3)
    assert "slower than linear" in _t6(tables, [0.40e-3 * cells_ratio * 0.5] * 3)
    within = _t6(tables, (0.40e-3 * cells_ratio, 0.43e-3 * cells_ratio, 0.45e-3 * cells_ratio))
    assert "neither faster nor slower than linear is claimed" in within
    assert "The paper's time grows faster than ours" in within


def _twin_set(tables, safety, contacts, clearance, times):  # type: ignore[no-untyped-def]
    return tables.TwinSet(safety, "smoothed", len(times), dict(times), {g: 10.0 for g in times}, clearance,
                          contacts, contacts)


def _probes(base: float, step: float, n: int = 8) -> dict[str, float]:
    return {f"P-{i}": base + step * i for i in range(1, n + 1)}


def test_twin_safety_benefit_is_computed_not_asserted(tables) -> None:  # type: ignore[no-untyped-def]
    times = _probes(10.0, 2.0)
    raw = _twin_set(tables, 0.15, 0, 0.20, _probes(11.0, 3.0))
    s0 = _twin_set(tables, 0.0, 0, 0.072, times)
    s15 = _twin_set(tables, 0.15, 0, 0.204, _probes(10.5, 2.0))
    text = " ".join(tables.twin_text(raw, s15, s0))
    assert "contact-free" not in text
    assert "Both safety distances ran without contact; the benefit shown is in the minimum body clearance, which rises: 0.072 -> 0.204 m" in text
    assert "**Differs:** the paper's claim that the safety distance makes the robot faster" in text
    assert "**Agrees:** the paper's claim that fewer turns make the robot faster" in text
    touching = _twin_set(tables, 0.0, 3, 0.0, times)
    assert "fewer contacts: 3 -> 0 runs" in " ".join(tables.twin_text(raw, s15, touching))
    quicker = _twin_set(tables, 0.15, 0, 0.05, _probes(9.0, 2.0))
    text = " ".join(tables.twin_text(raw, quicker, s0))
    assert "**Agrees:** the paper's claim that the safety distance" in text and "does not rise" in text
    # an even split, or too few probes, is no direction (sign test), whatever the medians say
    mixed = _twin_set(tables, 0.15, 0, 0.204, {g: t + (0.5 if i % 2 else -0.4) for i, (g, t) in enumerate(times.items())})
    assert "**No clear direction:** the paper's claim that the safety distance" in " ".join(tables.twin_text(raw, mixed, s0))
    two = {g: times[g] for g in ("P-1", "P-2")}
    few = " ".join(tables.twin_text(_twin_set(tables, 0.15, 0, 0.2, {g: t + 1 for g, t in two.items()}),
                                    _twin_set(tables, 0.15, 0, 0.2, two), _twin_set(tables, 0.0, 0, 0.1, two)))
    assert few.count("**No clear direction:**") == 2 and "p = 0.5" in few


def test_sign_test_is_the_exact_binomial_test(tables) -> None:  # type: ignore[no-untyped-def]
    # two-sided: 2 * P(X <= min(wins, losses)) for X ~ Binomial(n, 1/2), capped at 1
    assert tables.sign_test_p(12, 0) == pytest.approx(2 / 2**12, rel=1e-12)
    assert tables.sign_test_p(8, 0) == pytest.approx(2 / 2**8, rel=1e-12)
    assert tables.sign_test_p(9, 2) == pytest.approx(2 * (1 + 11 + 55) / 2**11, rel=1e-12)
    assert tables.sign_test_p(2, 9) == tables.sign_test_p(9, 2)
    assert tables.sign_test_p(6, 6) == tables.sign_test_p(1, 0) == tables.sign_test_p(0, 0) == 1.0
    assert tables.sign_test_p(7, 1) > tables.SIGN_TEST_P > tables.sign_test_p(8, 0)  # 0.070, 0.0078: 8 of 8 decides


def test_the_twin_sample_is_every_nth_probe_and_the_passage_probe(tables) -> None:  # type: ignore[no-untyped-def]
    probes = tuple(f"P-{i:03d}" for i in range(42, 0, -1))
    assert sorted(tables.twin_sample(probes, False, 4, ("P-038",))) == [
        "P-001", "P-005", "P-009", "P-013", "P-017", "P-021", "P-025", "P-029", "P-033", "P-037", "P-038", "P-041"]
    assert tables.twin_sample(probes, False, 1) == frozenset(probes)
    assert tables.twin_sample(probes[:5], True, 4, ("P-099",)) == frozenset(probes[:5])  # a quick run: all


def test_revision_names_head_and_dirty_but_not_the_outputs(tables, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import subprocess

    assert tables.revision(tmp_path) == "no git commit (not a git checkout)"

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True, text=True).stdout.strip()

    git("init", "-q")
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "page.md").write_text("old\n")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    head = git("rev-parse", "HEAD")
    assert tables.revision(tmp_path) == f"commit {head}"
    (tmp_path / "page.md").write_text("regenerated\n")
    assert tables.revision(tmp_path, ["page.md"]) == f"commit {head}"
    (tmp_path / "a.py").write_text("x = 2\n")
    assert tables.revision(tmp_path, ["page.md"]) == f"commit {head} (dirty: 1 changed file(s))"


def test_the_task_list_holds_every_experiment_the_page_reads_longest_first(tables) -> None:  # type: ignore[no-untyped-def]
    probes = tuple(f"P-{i:03d}" for i in range(1, 43))
    named = tables._jobs(False, 1, probes)
    names = [name for name, _ in named]
    assert len(names) == len(set(names))
    expected = {"small", "t6", "t5 0.0", "t5 0.15", "t5 point", "scale 0.1", "scale 0.05"}
    assert expected <= set(names)
    twin = [job for name, job in named if name.startswith("twin ")]
    sample = tables.twin_sample(probes, False, tables.TWIN_STRIDE, ("P-038",))
    assert len(sample) == len(probes[::tables.TWIN_STRIDE]) + 1
    driven = sorted((task.config.safety_m, m, p) for _, (task, _r) in twin for m in task.drive for p in task.probes)
    assert driven == sorted((s, m, p) for s, _methods, every, sampled in tables.TWIN_SETS for p in probes
                            for m in (*every, *(sampled if p in sample else ())))
    planned = sorted((task.config.safety_m, m, p) for _, (task, _r) in twin for m in task.methods for p in task.probes)
    assert planned == sorted((s, m, p) for s, methods, every, _sampled in tables.TWIN_SETS for m in methods
                             for p in (probes if every else sorted(sample)))
    assert all(task.simulate and task.config.cell_m == 0.10 for _, (task, _r) in twin)
    # the response rows ride on the 15 cm twin tasks (each route driven once), every probe once
    response = [p for _, (task, r) in twin if r for p in task.probes]
    assert sorted(response) == list(probes) and all(t.config.safety_m == 0.15 for _, (t, r) in twin if r)
    # every sweep grid is planned for every probe exactly once: by its own chunks or by the twin (10 cm, 15 cm)
    for cell in tables.SWEEP_CELLS:
        for safety in tables.SWEEP_SAFETIES:
            own = [task for name, (kind, task) in named if kind == "grid" and task.config.cell_m == cell
                   and task.config.safety_m == safety]
            own += [task for _, (task, _r) in twin if task.config.cell_m == cell and task.config.safety_m == safety
                    and len(task.methods) == 4]
            assert sorted(p for task in own for p in task.probes) == list(probes), (cell, safety)
    # the longest tasks go first: a twin task leads, and every twin task comes before the small experiments
    assert names[0].startswith("twin ")
    last_twin = max(i for i, n in enumerate(names) if n.startswith("twin "))
    assert all(names.index(n) > last_twin for n in names if n in expected or n.startswith(("sweep 0.6", "sweep 0.3")))
    assert not any(name.startswith("response ") for name in names)
    with_5cm = [name for name, _ in tables._jobs(False, 1, probes, (0.10, 0.05))]
    assert sum(name.startswith("response 0.05") for name in with_5cm) == 4


def test_grid_rows_gather_chunks_in_probe_order(tables) -> None:  # type: ignore[no-untyped-def]
    from reports.sweep import SweepRow

    def row(goal, method):  # type: ignore[no-untyped-def]
        return SweepRow(cell_m=0.05, safety_m=0.0, clearance_m=0.3, grid_rows=1, grid_cols=1, grid_time_s=0.0,
                        start="dock DOCK-A", goal=goal, method=method, status="ok")

    res = tables.Results(values={"sweep 0.05 0.0 0": (row("probe P-001", "astar4"), row("probe P-001", "smoothed"),
                                                       row("probe P-003", "astar4")),
                                 "sweep 0.05 0.0 1": (row("probe P-002", "astar4"), row("probe P-002", "smoothed")),
                                 "sweep 0.05 0.15 0": (row("probe P-009", "astar4"),)})
    got = [(r.goal, r.method) for r in tables.grid_rows(res, 0.05, 0.0)]
    assert got == [("probe P-001", "astar4"), ("probe P-001", "smoothed"), ("probe P-002", "astar4"),
                   ("probe P-002", "smoothed"), ("probe P-003", "astar4")]


# ----------------------------------------------------------------------------------------------- response section
def _response(tables, probe, paper, timed, bound, turns=3, length=20.0, bound_length=19.0):  # type: ignore[no-untyped-def]
    return tables.ResponseRow(0.10, probe, length, turns, bound_length, bound, paper, timed, timed, 0.3, 0.25, 0, 0)


def test_spearman_ranks_with_ties(tables) -> None:  # type: ignore[no-untyped-def]
    assert tables.spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert tables.spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert tables.spearman([1, 1, 2], [5, 6, 7]) == pytest.approx(np.corrcoef([1.5, 1.5, 3], [1, 2, 3])[0, 1])
    assert np.isnan(tables.spearman([1, 1, 1], [1, 2, 3])) and np.isnan(tables.spearman([1, 2], [1, 2]))


def test_response_stats_median_worst_and_long_routes(tables) -> None:  # type: ignore[no-untyped-def]
    rows = [_response(tables, "P-1", 20.0, 11.0, 10.0), _response(tables, "P-2", 30.0, 12.0, 10.0),
            _response(tables, "P-3", 12.0, 8.0, 3.0, bound_length=2.0), _response(tables, "P-4", None, 11.0, 10.0)]
    paper = tables.response_stats(rows, "paper")
    assert paper.reached == 3 and paper.median_ratio == pytest.approx(3.0)
    assert (paper.worst_probe, paper.worst_ratio) == ("P-3", pytest.approx(4.0))  # short: in the worst, not the long
    assert (paper.long_worst_probe, paper.long_worst_ratio) == ("P-2", pytest.approx(3.0))
    timed = tables.response_stats(rows, "timed")
    assert timed.reached == 4 and timed.long_worst_probe == "P-2"


def test_response_text_flips_with_the_data(tables) -> None:  # type: ignore[no-untyped-def]
    # more turns, more time lost with the paper's follower; the timed route loses the same whatever the turns
    fast = [_response(tables, f"P-{i}", 10.0 + 2 * i, 10.5, 10.0, turns=i) for i in range(1, 7)]
    text = " ".join(tables.response_text(fast, 0.15))
    assert "Ours is faster: the timed route beats the paper's for 6 of the 6" in text
    assert "the timed route meets the median target" in text and "the paper's route misses the median target" in text
    assert ("**Agrees:** with the paper-style follower the twin time over the bound (a ratio, so that the route's "
            "length does not count) rises") in text
    assert "fewer turns is one way to arrive sooner" in text
    assert "is not length but driving" in text
    assert "the worst 2.200 (P-6, shortest path 19.0 m) -> 1.050 (P-1, shortest path 19.0 m)" in text
    short = fast + [_response(tables, "P-7", 30.0, 20.0, 10.0, bound_length=3.0)]
    text = " ".join(tables.response_text(short, 0.15))
    assert "(P-7, shortest path 3.0 m: under 5 m, where the rotations" in text
    same = [_response(tables, "P-1", 30.0, 20.0, 10.0, bound_length=3.0), _response(tables, "P-2", 12.0, 11.0, 10.0)]
    assert "3.000 (P-1, shortest path 3.0 m: under 5 m" in " ".join(tables.response_text(same, 0.15))
    assert "-> 2.000 (the same probe)" in " ".join(tables.response_text(same, 0.15))
    paper = (10.5, 10.7, 10.4, 10.6, 10.3, 10.8)  # time lost against turns 6 ... 1: Spearman rho -0.14
    slow = [_response(tables, f"P-{i}", paper[i - 1], 13.0 + i, 10.0, turns=7 - i) for i in range(1, 7)]
    text = " ".join(tables.response_text(slow, 0.15))
    assert "Ours is slower: the timed route beats the paper's for 0 of the 6" in text
    assert "the timed route misses the median target" in text and "the paper's route meets the median target" in text
    assert "**Not shown:**" in text and "shows no clear relation" in text
    assert "fewer turns is one way" not in text
    assert "outside issue 19's 3 %" not in text  # the estimate equals the twin time here
    mixed = fast[:3] + slow[3:]  # 3 faster, 3 slower: no direction, whatever the medians
    assert "No clear difference: the timed route beats the paper's for 3 of the 6" in " ".join(
        tables.response_text(mixed, 0.15))
    below = [tables.ResponseRow(0.1, "P-1", 20, 3, 19, 10, 12, 11, 11.5, 0.10, 0.2, 2, 0)] * 3
    text = " ".join(tables.response_text(below, 0.15))
    assert "0.100 m (BELOW the safety distance" in text and "6 contact event(s)" in text
    assert "outside issue 19's 3 %" in text  # 11.5 against 11: 4.5 %


def test_ratio_bars_are_a_well_formed_svg_with_two_bars_per_probe(tables) -> None:  # type: ignore[no-untyped-def]
    import xml.etree.ElementTree as ET

    rows = [_response(tables, "P-1", 20.0, 11.0, 10.0), _response(tables, "P-2", None, 12.0, 10.0)]
    root = ET.fromstring(tables.ratio_bars_svg(rows, title="t"))
    bars = [r for r in root.iter("{http://www.w3.org/2000/svg}rect") if r.find("{http://www.w3.org/2000/svg}title")
            is not None]
    assert [b.find("{http://www.w3.org/2000/svg}title").text for b in bars] == ["P-1: 2.000", "P-1: 1.100",
                                                                                 "P-2: 1.200"]


@pytest.mark.slow
def test_quick_build_writes_the_page_and_its_figures(tables, tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Every table, figure and the twin section from real (reduced) experiments; the sweep over the three coarse
    cell sizes only (its 10 and 5 cm grids took most of the sweep's time; the page's code is the same for any
    list of cells)."""
    import xml.etree.ElementTree as ET

    monkeypatch.setattr(tables, "SWEEP_CELLS", (0.60, 0.30, 0.20))
    text = tables.build(tmp_path, quick=True, jobs=1)
    assert (tmp_path / "paper-comparison.md").read_text() == text
    for name in tables.OUTPUTS[1:]:
        assert ET.parse(tmp_path / name).getroot().tag.endswith("svg")
    assert "Quick run" in text and "contact-free" not in text and "under 30 s" not in text
    assert "Source: commit " in text or "Source: no git commit" in text
