"""Benchmark problem sets: the LPs and QPs graspregion solves, each with its exact answer.

Problems are drawn from the paper's object and from random convex and nonconvex polygons with 4 to
16 edges, for 2 to 4 fingers. Every problem carries an exact answer computed without an LP or QP
solver:

``screening``
    The equilibrium-margin LP of an edge combination (eq. 4); exact optimum: the closed-form
    margin (:func:`graspregion.screening.equilibrium_margins`).
``membership``
    The direct contact-force LP at a placement (forces and torque balanced, ``k >= 0``,
    ``1'k = 1``, minimising the largest residual); exact answer: graspable or not, from the sign
    test on the hyperplanes, for placements at least ``1e-3`` of the object's size from the
    region's boundary.
``emptiness``
    The Chebyshev-centre LP of a region piece (eq. 22-23); exact answer: empty or not, from
    vertex enumeration.
``redundancy``
    The redundancy LP of one inequality of a piece; exact optimum: the largest value of that
    inequality over the vertices (enumerated) of the polytope the LP ranges over.
``forces`` and ``forces-wrench``
    The minimum-norm force QP at a graspable placement, without and with a gravity wrench;
    exact optimum by enumerating active sets (:func:`benchmarks.exact.min_norm_by_active_sets`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import graspregion as gr
from graspregion.forces import force_problem
from graspregion.paper import PAPER_VERTICES
from graspregion.screening import equilibrium_margins

from .contact import contact_rows, margin_lp
from .exact import min_norm_by_active_sets

SETS = ("screening", "membership", "emptiness", "redundancy", "forces", "forces-wrench")
LP_SETS = SETS[:4]
QP_SETS = SETS[4:]
DECISION_TOL = 1e-7


@dataclass
class Problem:
    """One benchmark problem. LPs: min c x s.t. A_ub x <= b_ub, A_eq x = b_eq. QPs: min |x|^2 s.t.
    G x <= h, A x = b. ``exact`` is the exact optimum, or None where only ``feasible`` (an exact
    decision: the LP optimum is at most ``DECISION_TOL``) is known."""

    set: str
    name: str
    edges: int
    fingers: int
    data: dict[str, Any]
    exact: float | None = None
    decision: bool | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def is_correct(self, objective: float) -> bool:
        if self.set in QP_SETS:
            return abs(objective - self.exact) <= 1e-6 * max(1.0, abs(self.exact))
        if self.decision is not None:
            return (objective <= DECISION_TOL) == self.decision
        return abs(objective - self.exact) <= DECISION_TOL * max(1.0, abs(self.exact))


def polygons(rng: np.random.Generator) -> list[tuple[str, np.ndarray]]:
    shapes = [("paper", np.array(PAPER_VERTICES))]
    for d in (4, 6, 8, 12, 16):
        angles = np.sort((np.arange(d) + rng.uniform(0.2, 0.8, d)) * 2 * np.pi / d)
        shapes.append((f"convex{d}", 5 * np.column_stack([np.cos(angles), np.sin(angles)])))
        radii = 5 * rng.uniform(0.45, 1.0, d)
        shapes.append((f"star{d}", np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])))
    return shapes


def random_star(n: int, seed: int = 0, radius: float = 5.0) -> gr.Polygon:
    """A random star-shaped ``n``-gon, the same for the same ``n`` and ``seed``.

    Vertex ``i`` is at angle ``(i + u_i) 2 pi / n`` with ``u_i ~ U(0.2, 0.8)`` (sorted angles, at
    least ``0.4 * 2 pi / n`` apart, so no edge is vanishingly short) and radius
    ``radius * U(0.45, 1)``, both from ``numpy.random.default_rng(seed)``. Star-shaped about the
    origin, hence simple; nonconvex for almost every draw once ``n >= 4``.
    """
    rng = np.random.default_rng(seed)
    angles = (np.arange(n) + rng.uniform(0.2, 0.8, n)) * 2 * np.pi / n
    radii = radius * rng.uniform(0.45, 1.0, n)
    return gr.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))


def build(sets: tuple[str, ...] = SETS, per_set: int = 120, seed: int = 0) -> list[Problem]:
    """About ``per_set`` problems of each set, spread over the polygons, 2-4 fingers and mu."""
    rng = np.random.default_rng(seed)
    shapes = polygons(rng)
    cases = [(name, vertices, fingers, mu) for name, vertices in shapes for fingers in (2, 3, 4) for mu in (0.3, 0.6)]
    cases = [c for c in cases if c[2] <= len(c[1])]
    quota = max(1, -(-per_set // len(cases)))
    problems: list[Problem] = []
    for name, vertices, fingers, mu in cases:
        polygon = gr.Polygon(vertices)
        label = f"{name}-n{fingers}-mu{mu}"
        if "screening" in sets:
            problems += _screening(polygon, label, fingers, mu, quota, rng)
        candidates = list(gr.analyze(polygon, fingers, mu).candidates)
        rng.shuffle(candidates)
        if "membership" in sets:
            problems += _membership(polygon, label, candidates, quota, rng)
        if fingers <= 3 and {"emptiness", "redundancy"} & set(sets):
            problems += _pieces(polygon, label, candidates, quota, rng, sets)
        if fingers <= 3 and set(QP_SETS) & set(sets):
            problems += _forces(polygon, label, candidates, quota, rng, sets)
    by_set: dict[str, list[Problem]] = {}
    for problem in problems:
        by_set.setdefault(problem.set, []).append(problem)
    return [p for s in sets for p in by_set.get(s, [])[:per_set]]


def _screening(polygon, label, fingers, mu, quota, rng):
    combos = np.array(list(itertools.combinations(range(polygon.num_edges), fingers)))
    chosen = combos[rng.permutation(len(combos))[:quota]]
    margins = equilibrium_margins(polygon, chosen, mu)
    out = []
    for combo, margin in zip(chosen, margins, strict=True):
        data = margin_lp(polygon.contacts(tuple(combo), mu).friction_matrix)
        out.append(
            Problem(
                "screening",
                f"{label}-{'-'.join(map(str, combo))}",
                polygon.num_edges,
                fingers,
                data,
                exact=float(margin),
            )
        )
    return out


def _membership(polygon, label, candidates, quota, rng):
    out = []
    for candidate in candidates:
        region = candidate.region
        for _ in range(4):
            if len(out) >= quota:
                return out
            l = rng.uniform(0, region.lengths)
            distance = np.min(np.abs(region.signed_distances(l)))
            if distance < 1e-3 * polygon.size:
                continue
            data = margin_lp(contact_rows(polygon, candidate.edges, l, candidate.mu))
            out.append(
                Problem(
                    "membership",
                    f"{label}-{candidate.edges}-{len(out)}",
                    polygon.num_edges,
                    len(candidate.edges),
                    data,
                    decision=bool(region.contains(l)),
                )
            )
    return out


def _pieces(polygon, label, candidates, quota, rng, sets):
    out: list[Problem] = []
    for candidate in candidates[:3]:
        region = candidate.region
        n = region.fingers
        scale = polygon.size
        A = region.moment_A / np.linalg.norm(region.moment_A, axis=0)
        b = region.moment_b / np.linalg.norm(region.moment_A, axis=0)
        box_A = np.vstack([-np.eye(n), np.eye(n)])
        box_b = np.concatenate([np.zeros(n), region.lengths]) / scale
        pairs = list(itertools.combinations(range(A.shape[1]), 2))
        rng.shuffle(pairs)
        for q, r in pairs[:quota]:
            for side in (1, 2):
                sign = 1.0 if side == 1 else -1.0
                rows = np.vstack([-sign * A[:, q], sign * A[:, r], box_A])
                rhs = np.concatenate([[sign * b[q] / scale, -sign * b[r] / scale], box_b])
                vertices = gr.compute_polytope_vertices(rows, rhs)
                if "emptiness" in sets:
                    cap = np.zeros((1, n + 1))
                    cap[0, -1] = 1.0
                    data = {
                        "c": np.concatenate([np.zeros(n), [-1.0]]),
                        "A_ub": np.vstack([np.hstack([rows, np.ones((len(rows), 1))]), cap]),
                        "b_ub": np.concatenate([rhs, [1.0]]),
                    }
                    # Non-empty exactly when the largest inscribed radius is >= 0: objective <= 0.
                    out.append(
                        Problem(
                            "emptiness",
                            f"{label}-{candidate.edges}-V{q}{r}{side}",
                            polygon.num_edges,
                            n,
                            data,
                            decision=bool(len(vertices)),
                        )
                    )
                if "redundancy" in sets and len(vertices):
                    i = int(rng.integers(len(rows)))
                    others = np.delete(np.arange(len(rows)), i)
                    A_ub = np.vstack([rows[others], rows[i : i + 1]])
                    b_ub = np.concatenate([rhs[others], [rhs[i] + 1.0]])
                    corners = gr.compute_polytope_vertices(A_ub, b_ub)
                    exact = -float(np.max(corners @ rows[i]))
                    data = {"c": -rows[i], "A_ub": A_ub, "b_ub": b_ub}
                    out.append(
                        Problem(
                            "redundancy",
                            f"{label}-{candidate.edges}-V{q}{r}{side}-row{i}",
                            polygon.num_edges,
                            n,
                            data,
                            exact=exact,
                        )
                    )
    return [p for p in out if p.set in sets]


def _forces(polygon, label, candidates, quota, rng, sets):
    out = []
    cx, _ = polygon.centroid
    for candidate in candidates:
        region = candidate.region
        for _ in range(6):
            if len(out) >= 2 * quota:
                return out
            l = rng.uniform(0, region.lengths)
            if not region.contains(l):
                continue
            for kind, wrench in (("forces", (0.0, 0.0, 0.0)), ("forces-wrench", (0.0, -1.0, -cx))):
                if kind not in sets:
                    continue
                G, h, A, b = force_problem(candidate.contacts, l, np.array(wrench), 1.0)
                exact = min_norm_by_active_sets(G, h, A, b)
                if exact is None:
                    continue
                data = {"G": G, "h": h, "A": A, "b": b}
                out.append(
                    Problem(
                        kind,
                        f"{label}-{candidate.edges}-{len(out)}",
                        polygon.num_edges,
                        len(candidate.edges),
                        data,
                        exact=exact[0],
                    )
                )
    return out
