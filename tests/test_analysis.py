"""The pipeline (graspregion/analysis.py): analyze, Analysis, Candidate and CandidateList."""

import itertools
import resource
import subprocess
import sys
import warnings

import numpy as np
import oracles as o
import pytest
from helpers import ORACLE_CASE_IDS, ORACLE_CASES, case_analysis, random_polygon

import graspregion as gr


def test_four_fingers_on_a_ten_gon_is_quick_and_lazy():
    rng = np.random.default_rng(11)
    polygon = gr.Polygon(random_polygon(rng, 10, convex=True, angles="sorted", radius=5.0))
    analysis = gr.analyze(polygon, 4, 0.5)
    assert len(analysis.candidates) + len(analysis.rejected) == 210
    assert len(analysis.candidates) > 0
    assert all("region" not in vars(c) for c in analysis.candidates)  # nothing built yet
    candidate = analysis.candidates[0]
    assert candidate.region.volume > 0
    assert "region" in vars(candidate)


def test_analysis_lookup_and_ordering(paper):
    analysis = gr.analyze(paper, 2, 0.5)
    assert [c.edges for c in analysis.candidates] == sorted(c.edges for c in analysis.candidates)
    assert analysis.candidate((3, 1)).edges == (1, 3)
    with pytest.raises(gr.GraspRegionError, match="not a candidate"):
        analysis.candidate((0, 1))
    combos = {c.edges for c in analysis.candidates} | set(analysis.rejected)
    assert combos == set(itertools.combinations(range(4), 2))


@pytest.mark.parametrize("case", ORACLE_CASE_IDS)
def test_analyze_partitions_combinations(case):
    V, mu, n = ORACLE_CASES[case]
    an = case_analysis(case)
    cand = [tuple(int(i) for i in c.edges) for c in an.candidates]
    rej = {tuple(int(i) for i in e) for e in an.rejected}
    expected = o.direct_screen(V, n, mu)
    assert cand == expected
    assert rej == set(itertools.combinations(range(len(V)), n)) - set(expected)


def test_analyze_picks_the_lp_path_when_a_solver_is_named(paper):
    assert gr.analyze(paper, 3, 0.5).candidates[0].region.reduction == "enumerate"
    assert gr.analyze(paper, 3, 0.5, lp_solver="highs").candidates[0].region.reduction == "lp"
    assert gr.analyze(paper, 3, 0.5, screening="lp", reduction="lp").candidates[0].region.reduction == "lp"
    assert gr.analyze(paper, 3, 0.5, screening="closed-form").candidates[0].region.reduction == "enumerate"


def big_polygon(d, seed=0):
    return random_polygon(np.random.default_rng(seed), d, angles="sorted", min_gap=0.0, radii=(0.9, 1.0))


def test_ten_thousand_vertices_two_fingers_in_bounded_memory(tmp_path):
    """Screening C(10000, 2) ~ 5e7 combinations: seconds, and a few hundred MB at most, because
    combinations are screened in blocks and stored as a small integer array."""
    path = tmp_path / "big.npy"
    np.save(path, big_polygon(10_000))
    code = f"""
import resource, time, numpy as np, graspregion as gr
polygon = gr.Polygon(np.load({str(path)!r}))
start = time.perf_counter()
analysis = gr.analyze(polygon, 2, 0.5)
seconds = time.perf_counter() - start
candidate = analysis.candidates[len(analysis.candidates) // 2]
volume = candidate.region.volume
print(len(analysis.candidates), len(analysis.rejected), seconds, volume, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    candidates, rejected, seconds, volume, peak_kb = result.stdout.split()
    assert int(candidates) + int(rejected) == 10_000 * 9_999 // 2
    assert int(candidates) > 1_000_000
    assert float(volume) >= 0
    assert int(peak_kb) < 1_500_000  # well under the memory a list of millions of tuples would need
    assert float(seconds) < 120


def test_resource_module_is_available():
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss > 0


def test_candidate_steps(paper):
    candidate = gr.analyze(paper, 3, 0.5).candidate((0, 1, 3))
    assert candidate.fingers == 3 and candidate.lp_solver is None and candidate.reduction == "enumerate"
    contacts = candidate.contacts
    assert isinstance(contacts, gr.PlanarContacts) and contacts.edges == (0, 1, 3) and contacts.mu == 0.5
    np.testing.assert_array_equal(contacts.friction_matrix, paper.contacts((0, 1, 3), 0.5).friction_matrix)
    A, b = candidate.hyperplanes
    assert A.shape == (3, candidate.span_vectors.shape[1]) and b.shape == (A.shape[1],)
    assert not A.flags.writeable and not candidate.span_vectors.flags.writeable
    np.testing.assert_array_equal(candidate.region.moment_A, A)
    np.testing.assert_array_equal(candidate.region.moment_b, b)
    assert candidate.region is candidate.region  # built once
    analysis = gr.analyze(paper, 3, 0.5)
    assert analysis.candidates[1] is analysis.candidates[1] and analysis.candidates[-1].edges == (1, 2, 3)
    assert [c.edges for c in analysis.candidates[1:3]] == [(0, 1, 3), (0, 2, 3)]
    assert "CandidateList(4 candidates)" == repr(analysis.candidates)
    with pytest.raises(IndexError):
        analysis.candidates[4]


def test_bad_reduction_is_refused(paper):
    with pytest.raises(gr.InvalidInput, match="reduction must be one of auto, enumerate, lp"):
        gr.analyze(paper, 2, 0.5, reduction="simplex")
    with pytest.raises(gr.InvalidInput, match="screening must be one of"):
        gr.analyze(paper, 2, 0.5, screening="magic")


def test_nothing_deprecated_is_used_by_analyze(paper):
    with warnings.catch_warnings():
        warnings.simplefilter("error", gr.GraspRegionDeprecationWarning)
        for candidate in gr.analyze(paper, 3, 0.5, lp_solver="highs").candidates:
            _ = candidate.region.volume, candidate.region.pieces, candidate.force_closure_volume


# ------------------------------------------------------------------------------ deprecated names
def same_analysis(first, second):
    assert [c.edges for c in first.candidates] == [c.edges for c in second.candidates]
    assert list(first.rejected) == list(second.rejected)
    for a, b in zip(first.candidates, second.candidates, strict=True):
        assert a.region.reduction == b.region.reduction and a.lp_solver == b.lp_solver
        assert a.region.volume == pytest.approx(b.region.volume, rel=1e-9)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ({"method": "lp"}, {"screening": "lp", "reduction": "lp"}),
        ({"method": "lp-loop"}, {"screening": "lp-loop", "reduction": "lp"}),
        ({"method": "geometric"}, {"screening": "closed-form"}),
        ({"method": "auto"}, {}),
        ({"solver": "highs"}, {"lp_solver": "highs"}),
    ],
)
def test_deprecated_analyze_keywords(paper, old, new):
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"analyze\((method|solver)=\.\.\.\) is deprecated"):
        before = gr.analyze(paper, 3, 0.5, **old)
    same_analysis(before, gr.analyze(paper, 3, 0.5, **new))


def test_deprecated_geometric_screening_value(paper):
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match="screening='geometric' is deprecated; use screening='closed-form'"
    ):
        before = gr.analyze(paper, 3, 0.5, screening="geometric")
    same_analysis(before, gr.analyze(paper, 3, 0.5, screening="closed-form"))


def test_deprecated_candidate_attributes(paper):
    candidate = gr.Candidate(paper, (0, 1, 3), 0.5, "highs", "lp")  # positional: (lp_solver, reduction)
    assert candidate.lp_solver == "highs" and candidate.reduction == "lp"
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match="Candidate.solver is deprecated; use Candidate.lp_solver"
    ):
        assert candidate.solver == "highs"
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match="Candidate.method is deprecated; use Candidate.reduction"
    ):
        assert candidate.method == "lp"


def test_deprecated_force_closure_keywords(paper, rng):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    points = rng.uniform(0, 1, (50, 2)) * candidate.region.lengths
    expected = candidate.force_closure(placements=points, test="signs")
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"force_closure\(points=\.\.\.\) is deprecated; use placements="
    ):
        np.testing.assert_array_equal(candidate.force_closure(points=points), expected)
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"force_closure\(test='auto'\) is deprecated; use test='signs'"
    ):
        np.testing.assert_array_equal(candidate.force_closure(points, test="auto"), expected)
    with pytest.warns(gr.GraspRegionDeprecationWarning) as record:
        np.testing.assert_array_equal(candidate.force_closure(points, method="auto"), expected)
    assert any("force_closure(method=...) is deprecated; use test=" in str(w.message) for w in record)
    with pytest.warns(gr.GraspRegionDeprecationWarning, match=r"force_closure\(method=\.\.\.\)"):
        np.testing.assert_array_equal(
            candidate.force_closure(points, method="lp"), candidate.force_closure(points, test="lp")
        )


def test_deprecated_independent_regions_and_solver_keyword(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    new = candidate.independent_box(objective="width")
    with pytest.warns(
        gr.GraspRegionDeprecationWarning,
        match="Candidate.independent_regions is deprecated; use Candidate.independent_box",
    ):
        old = candidate.independent_regions(objective="width")
    np.testing.assert_array_equal(old.lower, new.lower)
    np.testing.assert_array_equal(old.upper, new.upper)
    with pytest.warns(
        gr.GraspRegionDeprecationWarning, match=r"independent_box\(solver=\.\.\.\) is deprecated; use conic_solver="
    ):
        old = candidate.independent_box(objective="width", solver="highs")
    pinned = candidate.independent_box(objective="width", conic_solver="highs")
    np.testing.assert_array_equal(old.lower, pinned.lower)
    np.testing.assert_array_equal(old.upper, pinned.upper)


def test_the_auto_test_warning_points_at_the_caller(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    with pytest.warns(gr.GraspRegionDeprecationWarning, match="test='auto'") as record:
        candidate.force_closure([4.0, 2.0], test="auto")
    assert [w.filename for w in record] == [__file__]


def test_the_other_deprecation_warnings_point_at_the_caller(paper):
    candidate = gr.analyze(paper, 2, 0.5).candidate((1, 3))
    for call in (
        lambda: gr.analyze(paper, 2, 0.5, method="geometric"),
        lambda: candidate.solver,
        lambda: candidate.independent_regions(objective="width"),
        lambda: candidate.force_closure(points=[4.0, 2.0]),
        lambda: candidate.region.force_closure([4.0, 2.0]),
        lambda: gr.optimal_placement(paper, candidate, 0.5),
    ):
        with pytest.warns(gr.GraspRegionDeprecationWarning) as record:
            call()
        assert [w.filename for w in record] == [__file__]
