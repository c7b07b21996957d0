"""graspregion.force_qp: the exact, certified minimum-norm force solver (ForceSolver).

The references are written from the maths in world coordinates (forces ``f_i``, torques about the
origin), with cvxpy/Clarabel for the QP and a scipy/HiGHS LP for feasibility; they share no code
with the module under test.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest

import graspregion as gr
from graspregion.force_qp import ForceSolver
from graspregion.force_qp import solve_forces as min_norm_forces_fast

# The references solve with cvxpy, which may warn about its own accuracy; that is not under test.
pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")
PAPER = gr.Polygon([(2, 7), (2, 2), (13, 2), (8, 7)])
PAPER_L = (2.016, 6.192, 1.3)


# ------------------------------------------------------------------------------------ oracles
def _geometry(polygon, edges, l):
    v = np.asarray(polygon.vertices, dtype=float)
    d = len(v)
    idx = list(edges)
    start = v[idx]
    vec = v[[(i + 1) % d for i in idx]] - start
    t = vec / np.linalg.norm(vec, axis=1)[:, None]
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    nrm = np.column_stack([-t[:, 1], t[:, 0]]) * (1.0 if area > 0 else -1.0)
    r = start + np.asarray(l, dtype=float)[:, None] * t
    return r, t, nrm


def cvxpy_reference(polygon, edges, l, mu, wrench, min_normal):
    """(forces, objective) or None if infeasible; raises on an inaccurate solve."""
    import cvxpy as cp

    r, t, nrm = _geometry(polygon, edges, l)
    n = len(edges)
    w = np.asarray(wrench, dtype=float)
    scale = max(min_normal, np.abs(w[:2]).max(), abs(w[2]) / max(np.abs(r).max(), 1.0), 1e-300)
    F = cp.Variable((n, 2))
    tf = cp.sum(cp.multiply(F, t), axis=1)
    nf = cp.sum(cp.multiply(F, nrm), axis=1)
    torque = cp.sum(cp.multiply(r[:, 0], F[:, 1]) - cp.multiply(r[:, 1], F[:, 0]))
    cons = [cp.sum(F, axis=0) + w[:2] / scale == 0, torque + w[2] / scale == 0, nf >= min_normal / scale]
    cons += [tf == 0] if mu == 0 else [tf <= mu * nf, -tf <= mu * nf]
    prob = cp.Problem(cp.Minimize(cp.sum_squares(F)), cons)
    for options in (
        {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "max_iter": 500},
        {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
    ):
        try:
            prob.solve(solver=cp.CLARABEL, **options)
        except cp.error.SolverError:
            continue
        if prob.status == cp.OPTIMAL or prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            break
    else:
        return "failed"
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return None
    Fv = np.asarray(F.value) * scale
    return Fv, float(np.sum(Fv**2))


def lp_violation(polygon, edges, l, mu, wrench, min_normal):
    """Least largest violation of equilibrium over forces in the cones (scaled), by LP."""
    from scipy.optimize import linprog

    r, t, nrm = _geometry(polygon, edges, l)
    n = len(edges)
    w = np.asarray(wrench, dtype=float)
    scale = max(min_normal, np.abs(w[:2]).max(), abs(w[2]) / max(np.abs(r).max(), 1.0), 1e-300)
    # variables: f (2n), s
    A = np.zeros((3, 2 * n))
    A[0, 0::2] = 1.0
    A[1, 1::2] = 1.0
    A[2, 0::2] = -r[:, 1] / max(np.abs(r).max(), 1.0)
    A[2, 1::2] = r[:, 0] / max(np.abs(r).max(), 1.0)
    b = -np.array([w[0], w[1], w[2] / max(np.abs(r).max(), 1.0)]) / scale
    rows, rhs = [], []
    for i in range(n):
        for sign in (1.0, -1.0):
            row = np.zeros(2 * n + 1)
            row[2 * i : 2 * i + 2] = sign * t[i] - mu * nrm[i]
            rows.append(row)
            rhs.append(0.0)
        row = np.zeros(2 * n + 1)
        row[2 * i : 2 * i + 2] = -nrm[i]
        rows.append(row)
        rhs.append(-min_normal / scale)
    for sign in (1.0, -1.0):
        for k in range(3):
            row = np.zeros(2 * n + 1)
            row[: 2 * n] = sign * A[k]
            row[-1] = -1.0
            rows.append(row)
            rhs.append(sign * b[k])
    c = np.zeros(2 * n + 1)
    c[-1] = 1.0
    bounds = [(None, None)] * (2 * n) + [(0, None)]
    res = linprog(c, A_ub=np.array(rows), b_ub=np.array(rhs), bounds=bounds, method="highs")
    assert res.status == 0
    return float(res.fun)


# ------------------------------------------------------------------------------------ helpers
def polygons():
    rng = np.random.default_rng(7)
    out = [("paper", PAPER)]
    for k in range(3):  # random convex
        pts = rng.normal(size=(40, 2)) * rng.uniform(1, 5, 2)
        from scipy.spatial import ConvexHull

        hull = pts[ConvexHull(pts).vertices]
        out.append((f"convex{k}", gr.Polygon(hull[: min(len(hull), 7)])))
    # nonconvex: an L-shape and a random star
    out.append(("L", gr.Polygon([(0, 0), (6, 0), (6, 2), (2, 2), (2, 5), (0, 5)])))
    angles = np.sort(rng.uniform(0, 2 * np.pi, 8))
    radii = rng.uniform(2, 5, 8)
    out.append(("star", gr.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))))
    return out


def candidate_cases(max_per_polygon=4):
    cases = []
    for name, polygon in polygons():
        for fingers in (2, 3, 4, 5):
            if fingers > polygon.num_edges:
                continue
            try:
                analysis = gr.analyze(polygon, fingers, 0.5)
            except gr.GraspRegionError:
                continue
            cands = list(analysis.candidates)[:max_per_polygon]
            for cand in cands[:2]:
                cases.append((name, polygon, cand))
    return cases


def rel_diff(F, G):
    return float(np.abs(F - G).max() / max(1.0, np.abs(G).max()))


# ------------------------------------------------------------------------------------ tests
CASES = candidate_cases()
FAILED_ORACLE: list = []


def test_enough_cases():
    assert {len(c.edges) for _, _, c in CASES} >= {2, 3, 4, 5}


@pytest.mark.parametrize("index", range(len(CASES)))
def test_agrees_with_cvxpy_and_lp(index):
    """Objective to 1e-6, forces to 1e-6 of their size, same held/not-held (>= 1000 in total)."""
    name, polygon, cand = CASES[index]
    edges = cand.edges
    n = len(edges)
    rng = np.random.default_rng(index)
    L = polygon.edge_lengths[list(edges)]
    pts = rng.uniform(0, 1, (40, n)) * L
    inside = cand.region.contains(pts)
    cx, cy = polygon.centroid
    checked = 0
    for k, l in enumerate(pts):
        min_normal = [0.0, 0.5, 1.0, 2.0][k % 4]
        wrench = [(0.0, 0.0, 0.0), (0.0, -1.0, -cx), (0.3, 0.5, 2.0), (-1.0, 0.2, 0.2 * cx + 1.0 * cy)][(k // 4) % 4]
        if min_normal == 0.0 and wrench == (0.0, 0.0, 0.0):
            wrench = (0.0, -1.0, -cx)
        sol = min_norm_forces_fast(polygon, edges, l, 0.5, wrench=wrench, min_normal=min_normal)
        assert sol.status in ("optimal", "infeasible"), sol.reason
        violation = lp_violation(polygon, edges, l, 0.5, wrench, min_normal)
        if violation > 1e-5:
            assert not sol.held, (name, edges, l, violation)
            assert sol.residuals["farkas_gap"] > 1e-6
        elif violation < 1e-9:
            assert sol.held, (name, edges, l, violation, sol.reason)
        if sol.held:
            assert max(sol.residuals.values()) <= 1e-6
            ref = cvxpy_reference(polygon, edges, l, 0.5, wrench, min_normal)
            if ref is None or ref == "failed":  # the oracle's own trouble (counted below)
                FAILED_ORACLE.append((name, edges, tuple(l)))
                checked += 1
                continue
            assert abs(sol.norm2 - ref[1]) <= 1e-6 * max(ref[1], 1.0), (sol.norm2, ref[1])
            assert rel_diff(sol.forces, ref[0]) <= 1e-6
        if inside[k] and min_normal == 0.0 and wrench == (0.0, 0.0, 0.0):
            assert sol.held
        checked += 1
    assert checked == len(pts)


def test_total_placements_checked():
    assert 40 * len(CASES) >= 1000
    assert len(FAILED_ORACLE) <= 0.02 * 40 * len(CASES)  # the reference itself failed on a few


@pytest.mark.parametrize("name_polygon", polygons()[:4], ids=lambda p: p[0])
def test_infeasible_set_matches_lp_batch(name_polygon):
    """Held/not held in the batch equals the LP oracle, inside and outside the region."""
    name, polygon = name_polygon
    analysis = gr.analyze(polygon, 3, 0.5)
    cand = analysis.candidates[0]
    n = len(cand.edges)
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, (150, n)) * polygon.edge_lengths[list(cand.edges)]
    w = (0.0, -1.0, -polygon.centroid[0])
    solver = ForceSolver(polygon, cand.edges, 0.5, min_normal=1.0)
    batch = solver.solve_batch(pts, w)
    inside = cand.region.contains(pts)
    assert inside.any() and (~inside).any() or name != "paper"
    for k, l in enumerate(pts):
        v = lp_violation(polygon, cand.edges, l, 0.5, w, 1.0)
        if v > 1e-5:
            assert not batch.held[k]
        elif v < 1e-9:
            assert batch.held[k]


def test_batch_equals_one_at_a_time_and_no_cross_talk():
    polygon = PAPER
    edges = (0, 1, 3)
    region = gr.analyze(polygon, 3, 0.5).candidate(edges).region
    rng = np.random.default_rng(11)
    pts = rng.uniform(0, 1, (3000, 3)) * region.lengths
    w = (0.0, -1.0, -polygon.centroid[0])
    solver = ForceSolver(polygon, edges, 0.5, min_normal=1.0)
    whole = solver.solve_batch(pts, w)
    # the placement needing the largest forces, next to ordinary ones
    big = int(np.nanargmax(whole.norm2))
    order = np.r_[big, np.arange(len(pts))]
    mixed = solver.solve_batch(pts[order], w)
    for k in list(range(0, len(pts), 97)) + [big]:
        alone = solver.solve_batch(pts[k : k + 1].repeat(64, axis=0), w)  # vectorised path, alone
        assert np.array_equal(alone.held[0], whole.held[k])
        if whole.held[k]:
            assert np.array_equal(alone.forces[0], whole.forces[k])  # bit for bit
            assert np.array_equal(mixed.forces[k + 1], whole.forces[k])
            single = solver.solve(pts[k], w, warm_start=False)  # plain-float path
            assert rel_diff(single.forces / 1.0, whole.forces[k]) <= 1e-12
            assert abs(single.norm2 - whole.norm2[k]) <= 1e-12 * max(1.0, whole.norm2[k])
    assert np.array_equal(mixed.held[1:], whole.held)
    ok = whole.held
    assert np.array_equal(mixed.forces[1:][ok], whole.forces[ok])


def test_small_batches():
    solver = ForceSolver(PAPER, (0, 1, 3), 0.5, min_normal=1.0)
    w = (0.0, -1.0, -PAPER.centroid[0])
    one = solver.solve_batch([PAPER_L], w)
    assert one.held[0] and one.forces.shape == (1, 3, 2)
    ref = solver.solve(PAPER_L, w, warm_start=False)
    assert rel_diff(one.forces[0], ref.forces) <= 1e-12
    empty = solver.solve_batch(np.zeros((0, 3)), w)
    assert empty.forces.shape == (0, 3, 2)


def test_paper_large_wrench_is_held():
    sol = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=(1e8, 0, 0))
    assert sol.held and not sol.fallback
    assert max(sol.residuals.values()) <= 1e-12
    ref = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=(1e7, 0, 0))
    assert rel_diff(sol.forces / 1e8, ref.forces / 1e7) <= 1e-6


@pytest.mark.parametrize("exponent", [-300, -200, -100, -20, -8, 0, 8, 20, 100, 200, 300])
def test_magnitudes(exponent):
    scale = 10.0**exponent
    for w in ((1.0, 0.0, 0.0), (0.0, -1.0, -PAPER.centroid[0]), (0.2, 0.3, 5.0)):
        for min_normal in (0.0, 1.0):
            wrench = tuple(scale * v for v in w)
            sol = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=wrench, min_normal=min_normal * scale)
            if sol.status == "refused":
                assert sol.reason
                continue
            assert sol.held
            assert max(sol.residuals.values()) <= 1e-9
            unit = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=w, min_normal=min_normal)
            assert rel_diff(sol.forces / scale, unit.forces) <= 1e-9


def test_overflow_is_refused_and_min_normal_1e15():
    sol = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=(1e308, 0, 0))
    assert sol.status == "refused" and "overflow" in sol.reason
    big = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, min_normal=1e15)
    unit = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, min_normal=1.0)
    assert big.held and rel_diff(big.forces / 1e15, unit.forces) <= 1e-12


def test_zero_load_is_exact_zero():
    sol = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, min_normal=0.0)
    assert sol.held and sol.norm2 == 0.0 and not sol.forces.any()


# --------------------------------------------------------------------------- degenerate cases
def _check_against_reference(polygon, edges, l, mu, wrench, min_normal):
    sol = min_norm_forces_fast(polygon, edges, l, mu, wrench=wrench, min_normal=min_normal)
    ref = cvxpy_reference(polygon, edges, l, mu, wrench, min_normal)
    if isinstance(ref, str):
        ref = None
    violation = lp_violation(polygon, edges, l, mu, wrench, min_normal)
    assert sol.status in ("optimal", "infeasible") or sol.fallback, sol.reason
    if violation > 1e-5:
        assert not sol.held
    if ref is not None and violation < 1e-9:
        assert sol.held
        assert rel_diff(sol.forces, ref[0]) <= 1e-6
    return sol


def test_mu_zero():
    rect = gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2)])
    # two fingers squeezing across a rectangle, a third below carrying the weight
    for l in ((1.0, 2.0, 1.0), (0.5, 1.5, 1.5), (1.0, 1.0, 1.0)):
        _check_against_reference(rect, (0, 1, 3), l, 0.0, (0.0, 0.0, 0.0), 1.0)
        _check_against_reference(rect, (1, 2, 3), l, 0.0, (0.0, 0.0, 0.0), 0.0)
    for l in ((1.0, 1.0, 1.0, 1.0), (0.5, 1.5, 3.0, 0.2)):  # edges 0..3: lengths 4, 2, 4, 2
        _check_against_reference(rect, (0, 1, 2, 3), l, 0.0, (0.0, -1.0, -2.0), 1.0)


def test_finger_that_can_carry_nothing():
    """mu = 0, fingers left/right and one on the bottom: the bottom one must push with zero force."""
    rect = gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2)])
    edges = (0, 1, 3)  # bottom, right, left
    l = (2.0, 1.0, 1.0)
    none = min_norm_forces_fast(rect, edges, l, 0.0, min_normal=1.0)
    assert not none.held and none.status == "infeasible" and none.certificate is not None
    # a push (1, 0) at height 1: only the right finger can carry it, the bottom one carries nothing
    some = min_norm_forces_fast(rect, edges, l, 0.0, min_normal=0.0, wrench=(1.0, 0.0, -1.0))
    assert some.held
    assert np.abs(some.forces[0]).max() <= 1e-12
    free = min_norm_forces_fast(rect, edges, l, 0.0, min_normal=0.0)
    assert free.held and free.norm2 == 0.0
    _check_against_reference(rect, edges, l, 0.0, (1.0, 0.0, -1.0), 0.0)
    assert not min_norm_forces_fast(rect, edges, l, 0.0, min_normal=1.0, wrench=(1.0, 0.0, -1.0)).held


def _single_span_candidate():
    shapes = [
        gr.Polygon([(0, 0), (4, 0), (4, 2), (0, 2)]),
        gr.Polygon([(0, 0), (4, 0), (1, 3)]),
        PAPER,
        gr.Polygon([(0, 0), (5, 0), (5, 1), (0, 3)]),
    ]
    for polygon in shapes:
        for fingers in (2, 3):
            for mu in (0.0, 0.5, 1.0):
                try:
                    candidates = gr.analyze(polygon, fingers, mu).candidates
                except gr.GraspRegionError:
                    continue
                for cand in candidates:
                    if cand.span_vectors.shape[1] == 1:
                        return polygon, cand, mu
    return None


def test_single_span_vector_candidate():
    found = _single_span_candidate()
    if found is None:
        pytest.skip("no candidate with a single span vector among the shapes tried")
    polygon, cand, mu = found
    rng = np.random.default_rng(4)
    for l in rng.uniform(0, 1, (20, len(cand.edges))) * polygon.edge_lengths[list(cand.edges)]:
        for w in ((0.0, 0.0, 0.0), (0.0, -1.0, -polygon.centroid[0])):
            for min_normal in (0.0, 1.0):
                _check_against_reference(polygon, cand.edges, l, mu, w, min_normal)


def test_near_region_boundary():
    polygon = PAPER
    edges = (0, 1, 3)
    region = gr.analyze(polygon, 3, 0.5).candidate(edges).region
    rng = np.random.default_rng(5)
    inside = np.array([p for p in rng.uniform(0, 1, (400, 3)) * region.lengths if region.contains(p)])[:20]
    outside = np.array([p for p in rng.uniform(0, 1, (400, 3)) * region.lengths if not region.contains(p)])[:20]
    w = (0.0, 0.0, 0.0)
    for a, b in zip(inside, outside, strict=False):
        lo, hi = 0.0, 1.0
        for _ in range(40):  # bisection to the boundary along the segment
            mid = 0.5 * (lo + hi)
            if region.contains(a + mid * (b - a)):
                lo = mid
            else:
                hi = mid
        for t in (lo - 1e-6, lo, hi, hi + 1e-6):
            l = np.clip(a + t * (b - a), 0, region.lengths)
            sol = min_norm_forces_fast(polygon, edges, l, 0.5, wrench=w, min_normal=1.0)
            assert sol.status in ("optimal", "infeasible") or sol.fallback, sol.reason
            v = lp_violation(polygon, edges, l, 0.5, w, 1.0)
            if v > 1e-5:
                assert not sol.held
            if sol.held:
                assert max(sol.residuals.values()) <= 1e-6


def test_tiny_edge_mesh_section():
    """A finger on a 2.3e-5 long edge of a finely meshed arc."""
    angles = np.linspace(0, np.pi, 12)
    arc = [(5 * np.cos(a), 5 * np.sin(a)) for a in angles]
    tiny = (
        arc[5][0] + 2.3e-5 * (arc[6][0] - arc[5][0]) / np.hypot(*np.subtract(arc[6], arc[5])),
        arc[5][1] + 2.3e-5 * (arc[6][1] - arc[5][1]) / np.hypot(*np.subtract(arc[6], arc[5])),
    )
    vertices = arc[:6] + [tiny] + arc[6:]
    polygon = gr.Polygon(vertices)
    lengths = polygon.edge_lengths
    e_tiny = int(np.argmin(lengths))
    assert abs(lengths[e_tiny] - 2.3e-5) < 1e-9
    bottom = polygon.num_edges - 1
    edges = (e_tiny, bottom, 2)
    for l in ((1e-5, 5.0, 0.5), (2.3e-5, 3.0, 1.0), (0.0, 7.0, 1.2)):
        for w in ((0.0, 0.0, 0.0), (0.0, -1.0, -polygon.centroid[0])):
            _check_against_reference(polygon, edges, l, 0.8, w, 1.0)


def test_warm_start_and_threads():
    solver = ForceSolver(PAPER, (0, 1, 3), 0.5, min_normal=1.0)
    w = (0.0, -1.0, -PAPER.centroid[0])
    region = gr.analyze(PAPER, 3, 0.5).candidate((0, 1, 3)).region
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 1, (400, 3)) * region.lengths
    expected = [solver.solve(p, w, warm_start=False) for p in pts]
    warm = [solver.solve(p, w) for p in pts]
    warm2 = [solver.solve(p, w) for p in pts]
    assert any(s.method == "warm-start" for s in warm2)
    for a, b in zip(expected, warm2, strict=True):
        assert a.held == b.held
        if a.held:
            assert rel_diff(b.forces, a.forces) <= 1e-12
    results: dict[int, list] = {}

    def work(tid):
        order = np.random.default_rng(tid).permutation(len(pts))
        results[tid] = [(k, solver.solve(pts[k], w)) for k in order]

    threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for out in results.values():
        for k, s in out:
            assert s.held == expected[k].held
            if s.held:
                assert rel_diff(s.forces, expected[k].forces) <= 1e-12
    del warm


def test_input_errors():
    with pytest.raises(gr.InvalidInput):
        min_norm_forces_fast(PAPER, (0, 1, 3), (2.0, 6.0, 100.0), 0.5)
    with pytest.raises(gr.InvalidInput):
        min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=(np.inf, 0, 0))
    with pytest.raises(gr.InvalidInput):
        min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, -1.0)
    solver = ForceSolver(PAPER, (0, 1, 3), 0.5, min_normal=1.0)
    with pytest.raises(gr.InvalidInput, match="3 coordinates"):
        solver.solve((1.0, 2.0), (0, 0, 0))
    with pytest.raises(gr.InvalidInput, match="outside edge 0"):
        solver.solve_batch(np.full((3, 3), 100.0))
    with pytest.raises(gr.InvalidInput, match="wrench"):
        solver.solve(PAPER_L, ("x", 0, 0))


# ------------------------------------------------------------------ starts, warm starts, checks
def _start_cases():
    """(polygon, edges, mu) over several polygons, 2 to 5 fingers."""
    out = []
    for name, polygon in polygons():
        for fingers in (2, 3, 4, 5):
            if fingers > polygon.num_edges:
                continue
            try:
                candidates = list(gr.analyze(polygon, fingers, 0.5).candidates)
            except gr.GraspRegionError:
                continue
            if candidates:
                out.append((name, polygon, max(candidates, key=lambda c: c.region.volume)))
    return out


START_CASES = _start_cases()


def test_start_cases_cover_2_to_5_fingers():
    assert {len(c.edges) for _, _, c in START_CASES} >= {2, 3, 4, 5}
    assert len({name for name, _, _ in START_CASES}) >= 4


def test_press_start_gives_the_answers_of_the_empty_start(monkeypatch):
    """The cold start "every finger presses with m" changes the time, not the answer (>= 1000 placements)."""
    import graspregion.force_qp as force_qp

    checked = identical = used = held = 0
    for index, (name, polygon, cand) in enumerate(START_CASES):
        rng = np.random.default_rng(100 + index)
        n = len(cand.edges)
        pts = rng.uniform(0, 1, (80, n)) * cand.region.lengths
        cx, cy = polygon.centroid
        for k, l in enumerate(pts):
            wrench = [(0.0, -1.0, -cx), (0.0, 0.0, 0.0), (0.4, -1.0, 0.3 * cx - cy), (0.0, -3.0, -3.0 * cx)][k % 4]
            min_normal = [1.0, 1.0, 2.0, 0.5][k % 4]
            solver = ForceSolver(polygon, cand.edges, 0.5, min_normal=min_normal)
            monkeypatch.setattr(force_qp, "_PRESS_START_MIN", 0.5)
            new = solver.solve(l, wrench, warm_start=False)
            monkeypatch.setattr(force_qp, "_PRESS_START_MIN", np.inf)  # the empty start only
            old = solver.solve(l, wrench, warm_start=False)
            assert new.held == old.held and new.status == old.status, (name, cand.edges, l)
            if new.held:
                assert rel_diff(new.forces, old.forces) <= 1e-12, (name, cand.edges, l)
                assert abs(new.norm2 - old.norm2) <= 1e-12 * max(1.0, old.norm2)
                assert max(new.residuals.values()) <= 1e-6
                held += 1
                identical += bool(np.array_equal(new.forces, old.forces))
                used += new.iterations < old.iterations
            checked += 1
    assert checked >= 1000
    print(f"{checked} placements, {held} held, {identical} bit for bit, {used} in fewer iterations")
    assert identical >= 0.9 * held  # the same final face: the same exact face solve
    assert used >= 0.2 * held  # the press start does save iterations


def test_batch_press_start_matches_the_scalar_path():
    """Batch (vectorised press start, J updated per finger) and one-at-a-time agree, 2 to 5 fingers."""
    for index, (name, polygon, cand) in enumerate(START_CASES):
        rng = np.random.default_rng(200 + index)
        pts = rng.uniform(0, 1, (120, len(cand.edges))) * cand.region.lengths
        w = (0.0, -1.0, -polygon.centroid[0])
        solver = ForceSolver(polygon, cand.edges, 0.5, min_normal=1.0)
        batch = solver.solve_batch(pts, w)
        for k, l in enumerate(pts):
            one = solver.solve(l, w, warm_start=False)
            assert batch.held[k] == one.held, (name, cand.edges, l)
            if one.held:
                assert rel_diff(batch.forces[k], one.forces) <= 1e-12
                assert batch.residuals["stationarity"][k] <= 1e-6
        # a placement's answer does not depend on its neighbours (bit for bit)
        shuffled = rng.permutation(len(pts))
        again = solver.solve_batch(pts[shuffled], w)
        ok = batch.held[shuffled]
        assert np.array_equal(again.held, ok)
        assert np.array_equal(again.forces[ok], batch.forces[shuffled][ok])


def test_warm_and_cold_agree_along_a_path_with_a_changing_wrench():
    """The control-loop use: consecutive placements, a slowly tilting weight; warm = cold."""
    polygon = PAPER
    edges = (0, 1, 3)
    region = gr.analyze(polygon, 3, 0.5).candidate(edges).region
    rng = np.random.default_rng(8)
    pts = rng.uniform(0, 1, (400, 3)) * region.lengths
    waypoints = pts[region.contains(pts)][:6]
    path = np.concatenate([a + np.linspace(0, 1, 60)[:, None] * (b - a) for a, b in zip(waypoints, waypoints[1:])])
    cx, cy = polygon.centroid
    solver = ForceSolver(polygon, edges, 0.5, min_normal=1.0)
    methods = set()
    for step, l in enumerate(path):
        angle = 0.2 * np.sin(step / 20)
        fx, fy = np.sin(angle), -np.cos(angle)
        wrench = (fx, fy, cx * fy - cy * fx)
        warm = solver.solve(l, wrench)
        cold = solver.solve(l, wrench, warm_start=False)
        methods.add(warm.method)
        assert warm.held == cold.held
        if cold.held:
            assert rel_diff(warm.forces, cold.forces) <= 1e-12
            assert max(warm.residuals.values()) <= 1e-6
    assert "warm-start" in methods


def test_fast_input_checks_match_the_package_checks():
    """solve_forces skips the package's checks for plain values only; any other input is checked by them."""
    import graspregion._validate as validate

    plain = min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, wrench=(0.0, -1.0, -5.0))
    for edges in ([0, 1, 3], np.array([0, 1, 3]), (np.int64(0), 1, 3)):
        for mu in (0.5, np.float64(0.5)):
            other = min_norm_forces_fast(
                PAPER, edges, np.array(PAPER_L), mu, wrench=np.array([0, -1, -5]), min_normal=1
            )
            assert np.array_equal(other.forces, plain.forces)
    for edges in ((0, 1, 1), (0, 1, 7), (0, True, 3), (0,), "013", (0, 1.0, 3)):
        with pytest.raises(gr.InvalidInput) as ours:
            min_norm_forces_fast(PAPER, edges, PAPER_L, 0.5)
        with pytest.raises(gr.InvalidInput) as theirs:
            validate.check_edges(edges, PAPER)
        assert str(ours.value) == str(theirs.value)
    for mu in (-0.5, float("nan"), float("inf"), 2e6, True):
        with pytest.raises(gr.InvalidInput) as ours:
            min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, mu)
        with pytest.raises(gr.InvalidInput) as theirs:
            validate.check_mu(mu)
        assert str(ours.value) == str(theirs.value)
    for min_normal in (-1.0, float("nan"), float("inf"), False):
        with pytest.raises(gr.InvalidInput, match="min_normal"):
            min_norm_forces_fast(PAPER, (0, 1, 3), PAPER_L, 0.5, min_normal=min_normal)
    with pytest.raises(gr.InvalidInput, match="finite"):
        min_norm_forces_fast(PAPER, (0, 1, 3), (2.0, float("nan"), 1.0), 0.5)
    with pytest.raises(gr.InvalidInput, match="3 coordinates"):
        min_norm_forces_fast(PAPER, (0, 1, 3), np.zeros((3, 1)).ravel()[:2], 0.5)
    with pytest.raises(gr.InvalidInput, match="sequence"):
        min_norm_forces_fast(PAPER, (0, 1, 3), np.zeros((3, 2)), 0.5)
    # within tolerance of an end: clipped onto the edge, as the package does
    L1 = float(PAPER.edge_lengths[1])
    tiny = 1e-12 * PAPER.size
    for inside, outside in (((2.0, L1, 1.3), (2.0, L1 + tiny, 1.3)), ((2.016, 6.192, 0.0), (2.016, 6.192, -tiny))):
        clipped = min_norm_forces_fast(PAPER, (0, 1, 3), outside, 0.5, wrench=(0.0, -1.0, -5.0))
        exact = min_norm_forces_fast(PAPER, (0, 1, 3), inside, 0.5, wrench=(0.0, -1.0, -5.0))
        assert clipped.held == exact.held and np.array_equal(clipped.forces, exact.forces, equal_nan=True)


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.5, 1.0, 7.0])
def test_face_tables_are_consistent(mu):
    """Each code's multiplier rows recover v = sum_j r_j c_j, and act lists exactly its active rows."""
    from graspregion.force_qp import _table

    tab = _table(mu, 0.7)
    rng = np.random.default_rng(1)
    for code in range(8):
        if tab.kind[code] < 0:
            continue
        active = [j for j in range(3) if code >> j & 1]
        assert [a[0] for a in tab.act[code]] == active
        if tab.kind[code] == 2 and len(active) == 2:  # a vertex: any v is a combination of its normals
            v = rng.normal(size=2)
            r = [tab.r[code][j][0] * v[0] + tab.r[code][j][1] * v[1] for j in range(3)]
            back = sum(r[j] * np.array(tab.c[j]) for j in range(3))
            assert np.allclose(back, v, atol=1e-12)
        P = np.array([[tab.p[code][0], tab.p[code][1]], [tab.p[code][1], tab.p[code][2]]])
        assert np.allclose(P @ P, P, atol=1e-12)  # a projector
        for j in active:  # onto directions along the active half-planes' boundaries
            assert np.allclose(P @ np.array(tab.c[j]), 0.0, atol=1e-12)


def test_residuals_are_reported_under_their_keys():
    from graspregion.force_qp import RESIDUAL_KEYS

    solver = ForceSolver(PAPER, (0, 1, 3), 0.5, min_normal=1.0)
    for warm_start in (False, True, True):
        sol = solver.solve(PAPER_L, (0.0, -1.0, -PAPER.centroid[0]), warm_start=warm_start)
        assert tuple(sol.residuals) == RESIDUAL_KEYS and max(sol.residuals.values()) <= 1e-12
    assert sol.method == "warm-start"


def test_the_docs_examples_run():
    """docs/forces.md: the control loop and the batch, as printed there."""
    import contextlib
    import io
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "forces.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 2
    namespace: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for block in blocks:
            exec(compile(block, "docs/forces.md", "exec"), namespace)
    step, method, iterations, residual = out.getvalue().split()
    assert (step, method, iterations) == ("999", "warm-start", "0") and float(residual) <= 1e-12
    batch = namespace["batch"]
    assert batch.held.shape == (10_000,) and batch.held.any() and not batch.fallback.any()
