"""Exact, certified minimum-norm grasp forces without an external solver (paper Section 5).

The problem (paper eq. 2-3 with Coulomb cones, as in :func:`graspregion.min_norm_forces`)::

    minimise   sum_i |f_i|^2
    subject to sum_i f_i + (w_x, w_y) = 0,
               sum_i (r_i - c) x f_i + tau_c = 0,            (torque about c, eq. 3)
               |t_i . f_i| <= mu (n_i . f_i),  n_i . f_i >= min_normal.

Algorithm
---------
Each finger force is written in its own orthonormal frame, ``f_i = N_i n_i + T_i t_i``, so the
objective is ``|x|^2`` with ``x = (N_1, T_1, ..., N_n, T_n)``, the equilibrium is three rows
``A x = b`` and the cones are three half-planes per finger, ``N_i >= m``,
``(mu N_i -+ T_i) / sqrt(1 + mu^2) >= 0`` (for ``mu = 0``, ``T_i = 0`` is built into the
finger's frame). The method is the **Goldfarb-Idnani dual active-set method** (the algorithm of
``quadprog``), chosen because

* it is *finite and monotone*: it starts from the equality-only minimum norm point and adds one
  violated half-plane at a time (dropping one when its multiplier would turn negative), the
  objective rising strictly at each full step, so it cannot cycle -- a plain semismooth Newton
  (primal-dual active set) iteration on the same problem was tried first and cycles on ~25 % of
  placements;
* it needs *no feasible starting point* and *proves infeasibility* by itself: when the violated
  half-plane's normal is a combination of the active ones with non-positive coefficients, those
  coefficients are a Farkas certificate (below);
* every step reduces to a **3 x 3 solve** thanks to the per-finger structure: for an active set
  whose per-finger faces are ``x_i in o_i + range(P_i)`` (``P_i`` a 2 x 2 projector: the whole
  plane, a line, or a point), the equality-constrained minimum is
  ``x_i = o_i + P_i A_i' lam`` with ``(sum_i A_i P_i A_i') lam = b - sum_i A_i o_i``, and a
  projection onto the null space of the active normals is ``P (v - A' theta)`` with the same
  3 x 3 matrix. Nothing is ever larger than 3 x 3, whatever the number of fingers.

The batch solver runs the iteration in lockstep over placements with index sets (each
placement's arithmetic is elementwise, in ``(n, m)`` finger-major arrays, so a placement's
answer does not depend on its neighbours: no cross-talk); the single-placement solver runs
the same iteration in plain Python floats, which for these tiny problems is several times faster
than any numpy call. :class:`ForceSolver` precomputes everything that does not depend on the
placement and warm-starts from the previous active set (one 3 x 3 solve and a KKT check when
the active set has not changed).

Scaling
-------
Forces are solved in units of ``M = max(min_normal, |w_x|, |w_y|, |tau_c| / s)``, computed
without overflow, so any magnitude from 1e-300 to 1e300 gives the same scaled problem. Answers
whose forces overflow (``M * |x| > 1.8e308``) are refused with a reason. ``M = 0`` (no load and
no minimum normal force) has the exact answer ``F = 0``.

Certificates
------------
*Held*: the final active set is re-solved exactly (3 x 3 solve), and the KKT residuals --
stationarity, equilibrium, cones, multiplier signs, complementarity -- are computed from the
answer, relative to ``max(1, max |x|)`` in scaled units (i.e. to the largest of the forces, the
wrench and the minimum normal force); the answer is accepted only when all are
``<= FORCE_RTOL`` (1e-6; they are typically 1e-15).
*Not held*: a Farkas vector ``y`` (in scaled wrench space) with, for every finger,
``rho_i = a_i . y + mu |b_i . y| <= 0`` (so ``sup_{x_i in K_i} y . A_i x_i = m rho_i`` is finite)
and ``gap = y . b - m sum_i rho_i > 0``: then ``y . (b - A x) >= gap`` for every ``x`` in the
cones, so every force system misses equilibrium by at least ``gap / |y|_1`` (scaled). It is
checked independently of how it was found, and accepted when ``gap / |y|_1 > FORCE_RTOL`` and
``max rho_i <= 1e-12 |y|_1``; this is the dual of the package's feasibility LP.
Anything else (an ill-conditioned active set, a certificate too weak to decide, the iteration
limit) goes to the fallback: graspregion's QP chain (:func:`graspregion.solvers.with_fallbacks`) for
the QP and its LP chain for the Farkas vector, whose
answers are re-certified the same way; the result says so (``fallback=True`` and ``method``).

Thread safety
-------------
There is no module-level mutable state. A :class:`ForceSolver` keeps its warm-start active set
in a :class:`threading.local`, so one instance may be shared across threads (each thread warm
starts from its own previous call).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .exceptions import InvalidInput, SolverError
from .solvers import note_fallback, polish, qp_residuals, run_qp, solve_lp, with_fallbacks
from .tolerances import (
    ACTIVE_SET_ADD_RTOL,
    ACTIVE_SET_DEPENDENT_RTOL,
    ACTIVE_SET_SINGULAR_RTOL,
    FARKAS_RECESSION_RTOL,
    FORCE_RTOL,
    LENGTH_RTOL,
    POLISH_ACTIVE_RTOL,
)

#: Iterations after which the active-set method gives up (and falls back); it has never taken
#: more than 20 on the test problems.
_MAX_ITER = 60
#: Placements per lockstep block in a batch (cache-sized; blocks are independent, never padded).
_CHUNK = 16384
#: Batches smaller than this run the plain-float path placement by placement (numpy's per-call
#: overhead dominates below it).
_SCALAR_BATCH = 48

__all__ = ["ForceBatch", "ForceSolution", "ForceSolver", "solve_forces"]

STATUS_OPTIMAL = "optimal"
STATUS_INFEASIBLE = "infeasible"
STATUS_REFUSED = "refused"
STATUS_UNCERTIFIED = "uncertified"
_CODE = {0: "running", 1: STATUS_OPTIMAL, 2: STATUS_INFEASIBLE, 3: STATUS_UNCERTIFIED, 4: STATUS_REFUSED}
RESIDUAL_KEYS = ("stationarity", "equality", "cone", "dual", "complementarity")


# --------------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class ForceSolution:
    """Minimum-norm forces at one placement, with their certificate.

    Attributes
    ----------
    held
        Whether finger forces hold the object (certified either way unless ``status`` is
        ``"refused"``).
    forces
        ``(n, 2)`` forces in the world frame, NaN when not held.
    norm2
        ``sum_i |f_i|^2`` (NaN when not held; ``inf`` when it overflows although the forces do
        not, e.g. for a 1e300 wrench).
    residuals
        KKT residuals relative to the magnitude (see the module docstring); for a not-held
        answer ``{"farkas_gap": gap / |y|_1, "farkas_recession": max rho_i / |y|_1}``.
    status
        ``"optimal"`` (held), ``"infeasible"`` (not held, with a Farkas certificate), ``"refused"``
        (a load or forces beyond what a float can hold) or ``"uncertified"`` (neither the exact
        method nor any backend could certify an answer: a placement feasible at most within
        tolerance).
    method
        ``"active-set"``, ``"warm-start"``, ``"trivial"`` or ``"fallback:<backend>"``.
    fallback
        Whether the fast path could not certify the answer and an external solver was used.
    iterations
        Active-set iterations (0 for an accepted warm start).
    certificate
        The Farkas vector ``y`` (scaled wrench space, ``(3,)``) when not held, else None.
    reason
        Human-readable explanation for a refusal or a fallback, else ``""``.
    """

    held: bool
    forces: NDArray[np.float64]
    norm2: float
    residuals: dict[str, float]
    status: str
    method: str
    fallback: bool = False
    iterations: int = 0
    certificate: NDArray[np.float64] | None = None
    reason: str = ""


@dataclass(frozen=True)
class ForceBatch:
    """Minimum-norm forces at many placements.

    Attributes
    ----------
    held
        ``(m,)`` bool.
    forces
        ``(m, n, 2)``, NaN where not held.
    norm2
        ``(m,)``, NaN where not held.
    residuals
        Each key of :data:`RESIDUAL_KEYS` maps to an ``(m,)`` array (NaN where not held), plus
        ``"farkas_gap"`` (NaN where held).
    status
        ``(m,)`` array of status strings.
    fallback
        ``(m,)`` bool: which placements needed the fallback.
    iterations
        ``(m,)`` active-set iterations.
    reasons
        Why a placement fell back or was refused, by index.
    solver
        ``"active-set"`` (graspregion's exact method), or the qpsolvers backend named.
    """

    held: NDArray[np.bool_]
    forces: NDArray[np.float64]
    norm2: NDArray[np.float64]
    residuals: dict[str, NDArray[np.float64]]
    status: NDArray[np.str_]
    fallback: NDArray[np.bool_]
    iterations: NDArray[np.int64]
    reasons: dict[int, str] = field(default_factory=dict)
    solver: str = "active-set"


# -------------------------------------------------------------------------------- per-finger tables
def _tables(mu: float, m: float) -> dict[str, tuple]:
    """Per active-pattern data of one finger, indexed by ``code = bit0 + 2 bit1 + 4 bit2``.

    Half-planes (``c_j . x_i >= d_j``): ``c0 = (1, 0), d0 = m``; ``c1 = (mu, -1)/k``,
    ``c2 = (mu, 1)/k``, ``d1 = d2 = 0``, ``k = sqrt(1 + mu^2)``. For each code: the projector
    ``P`` onto the face's directions (``pNN, pNT, pTT``), its offset ``o`` (``oN, oT``), and
    ``R`` (3 x 2) giving the active multipliers of a vector ``v`` in the span of the active
    normals (``v = sum_j r_j c_j``). Invalid codes (7, or rows 1-2 with ``mu = 0``) have NaN.
    """
    nan = math.nan
    k = math.sqrt(1.0 + mu * mu)
    c = ((1.0, 0.0), (mu / k, -1.0 / k), (mu / k, 1.0 / k))
    P = [None] * 8
    O = [None] * 8
    R = [None] * 8
    zero3 = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
    bad = ((nan, nan, nan), (nan, nan), ((nan, nan),) * 3)
    if mu == 0.0:
        P[0], O[0], R[0] = (1.0, 0.0, 0.0), (0.0, 0.0), zero3
        P[1], O[1], R[1] = (0.0, 0.0, 0.0), (m, 0.0), ((1.0, 0.0), (0.0, 0.0), (0.0, 0.0))
        for code in range(2, 8):
            P[code], O[code], R[code] = bad
    else:
        P[0], O[0], R[0] = (1.0, 0.0, 1.0), (0.0, 0.0), zero3
        P[1], O[1], R[1] = (0.0, 0.0, 1.0), (m, 0.0), ((1.0, 0.0), (0.0, 0.0), (0.0, 0.0))
        for code, row, (eN, eT) in ((2, 1, (1.0 / k, mu / k)), (4, 2, (1.0 / k, -mu / k))):
            P[code] = (eN * eN, eN * eT, eT * eT)
            O[code] = (0.0, 0.0)
            rows = [(0.0, 0.0)] * 3
            rows[row] = c[row]
            R[code] = tuple(rows)
        for code, (j1, j2), vertex in ((3, (0, 1), (m, mu * m)), (5, (0, 2), (m, -mu * m)), (6, (1, 2), (0.0, 0.0))):
            (a11, a21), (a12, a22) = c[j1], c[j2]  # columns c_j1, c_j2
            det = a11 * a22 - a12 * a21
            rows = [(0.0, 0.0)] * 3
            rows[j1] = (a22 / det, -a12 / det)
            rows[j2] = (-a21 / det, a11 / det)
            P[code], O[code], R[code] = (0.0, 0.0, 0.0), vertex, tuple(rows)
        P[7], O[7], R[7] = bad
    K = []
    for code in range(8):
        pNN, pNT, pTT = P[code]
        if pNN != pNN:
            K.append((-1, None))
        elif pNN == 1.0 and pTT == 1.0:
            K.append((0, None))
        elif pNN == 0.0 and pNT == 0.0 and pTT == 0.0:
            K.append((2, None))
        else:  # rank one e e': recover e exactly from the construction
            e = {1: (0.0, 1.0), 2: (1.0 / k, mu / k), 4: (1.0 / k, -mu / k)}[code] if mu > 0 else (1.0, 0.0)
            K.append((1, e))
    return {"c": c, "P": tuple(P), "O": tuple(O), "R": tuple(R), "K": tuple(K), "k": k}


def _scale_wrench(
    wrench: tuple[float, float, float], c: tuple[float, float], size: float, min_normal: float
) -> tuple[float, tuple[float, float, float], float]:
    """``(M, b, m)``: the magnitude, the scaled right-hand side of ``A x = b`` and ``min_normal / M``.

    Computed without overflow for any finite inputs (``M`` itself may be ``inf`` only when the
    answer would overflow too; the caller refuses it).
    """
    wx, wy, wt = wrench
    M0 = max(min_normal, abs(wx), abs(wy), abs(wt) / size)
    if M0 == 0.0:
        return 0.0, (0.0, 0.0, 0.0), 0.0
    sx, sy = wx / M0, wy / M0
    tau = wt / M0 / size - (c[0] * sy - c[1] * sx) / size  # torque about c, eq. 3, scaled
    M1 = max(min_normal / M0, abs(sx), abs(sy), abs(tau))
    return M0 * M1, (-sx / M1, -sy / M1, -tau / M1), min_normal / M0 / M1


# ------------------------------------------------------------------------------------ the solver
class ForceSolver:
    """Minimum-norm grasp forces for one candidate (edges, mu, min_normal), compiled for speed.

    For control loops: build it once per candidate, then call :meth:`solve` at each new placement
    (and load), or :meth:`solve_batch` for many placements. Everything that does not depend on the
    placement is precomputed here; per placement only the torque coefficients of the normal forces
    change, ``(r0_i - c + l_i t_i) x n_i / s``.

    Parameters
    ----------
    polygon
        The object.
    edges
        The fingers' edges, one per finger, distinct, in finger order.
    mu
        Coulomb friction coefficient, ``>= 0``.
    min_normal
        Least normal force each finger must press with (force units), ``>= 0``.
    fallback
        Whether to fall back to graspregion's QP and LP backends when the exact active-set method
        cannot certify an answer (rare: degenerate active sets); the answer then says so.

    Notes
    -----
    The warm-start active set lives in a :class:`threading.local`, so one instance may be shared
    between threads: each thread warm-starts from its own previous call, and the answers do not
    depend on the warm start (only the time does).

    Examples
    --------
    >>> import graspregion as gr
    >>> polygon = gr.Polygon([(2, 7), (2, 2), (13, 2), (8, 7)])
    >>> solver = gr.ForceSolver(polygon, (0, 1, 3), mu=0.5)
    >>> cx, cy = polygon.centroid
    >>> answer = solver.solve([2.016, 6.192, 1.3], wrench=(0, -1, -cx))
    >>> answer.held, answer.status
    (True, 'optimal')
    """

    def __init__(
        self, polygon: Any, edges: Sequence[int], mu: float, *, min_normal: float = 1.0, fallback: bool = True
    ) -> None:
        _validate.check_polygon(polygon)
        contacts = polygon.contacts(edges, mu)
        normal = _validate.check_nonnegative("min_normal", min_normal)
        self._setup(
            contacts.normals,
            contacts.tangents,
            contacts.starts,
            contacts.reference_point,
            contacts.size,
            contacts.mu,
            normal,
            lengths=contacts.lengths,
            fallback=fallback,
        )
        self.edges = contacts.edges

    @classmethod
    def from_contacts(cls, contacts: Any, *, min_normal: float = 1.0, fallback: bool = True) -> ForceSolver:
        """A solver for a contact model (:class:`graspregion.contact.PlanarContacts`)."""
        self = cls.__new__(cls)
        self._setup(
            contacts.normals,
            contacts.tangents,
            contacts.starts,
            contacts.reference_point,
            contacts.size,
            contacts.mu,
            _validate.check_nonnegative("min_normal", min_normal),
            lengths=contacts.lengths,
            fallback=fallback,
        )
        self.edges = contacts.edges
        return self

    def _setup(
        self,
        normals: ArrayLike,
        tangents: ArrayLike,
        starts: ArrayLike,
        reference_point: ArrayLike,
        size: float,
        mu: float,
        min_normal: float,
        *,
        lengths: ArrayLike | None,
        fallback: bool,
    ) -> None:
        nrm = np.asarray(normals, dtype=float).reshape(-1, 2)
        tan = np.asarray(tangents, dtype=float).reshape(-1, 2)
        r0 = np.asarray(starts, dtype=float).reshape(-1, 2)
        c = np.asarray(reference_point, dtype=float).reshape(2)
        n = len(nrm)
        self.n = n
        self.mu = float(mu)
        self.min_normal = float(min_normal)
        self.size = float(size)
        self.normals, self.tangents, self.starts, self.reference_point = nrm, tan, r0, c
        self.lengths = None if lengths is None else np.asarray(lengths, dtype=float).reshape(n)
        self.fallback = fallback

        def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
            return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]

        # Torque row: N_i (p_i + l_i sg_i) + T_i q_i (all / s); see the module docstring.
        self._p = cross(r0 - c, nrm) / size
        self._sg = cross(tan, nrm) / size
        self._q = cross(r0 - c, tan) / size
        self._c = (float(c[0]), float(c[1]))
        self._tables_m: dict[float, dict[str, Any]] = {}
        # Plain-float copies for the scalar path.
        self._fingers = tuple(
            (
                float(nrm[i, 0]),
                float(nrm[i, 1]),
                float(tan[i, 0]),
                float(tan[i, 1]),
                float(self._p[i]),
                float(self._sg[i]),
                float(self._q[i]),
            )
            for i in range(n)
        )
        self._lengths_list = None if self.lengths is None else tuple(float(v) for v in self.lengths)
        self._tol_l = LENGTH_RTOL * size
        self._local = threading.local()
        self._columns = tuple(
            np.ascontiguousarray(v, dtype=float)[:, None] for v in (nrm[:, 0], nrm[:, 1], tan[:, 0], tan[:, 1], self._q)
        )

    @classmethod
    def _light(cls, polygon: Any, edges: tuple[int, ...], mu: float, min_normal: float) -> ForceSolver:
        """A solver for :meth:`solve` only, built in plain floats (inputs already checked)."""
        self = cls.__new__(cls)
        c = polygon.reference_point.tolist()
        size = polygon.size
        normals = polygon.inward_normals.tolist()
        directions = polygon.edge_directions.tolist()
        starts = polygon.edge_starts.tolist()
        fingers = []
        for e in edges:
            nx, ny = normals[e]
            tx, ty = directions[e]
            dx, dy = starts[e][0] - c[0], starts[e][1] - c[1]
            fingers.append(
                (nx, ny, tx, ty, (dx * ny - dy * nx) / size, (tx * ny - ty * nx) / size, (dx * ty - dy * tx) / size)
            )
        self.n = len(edges)
        self.edges = edges
        self.mu, self.min_normal, self.size = mu, min_normal, size
        self._c = (c[0], c[1])
        self._fingers = tuple(fingers)
        self._tables_m = {}
        self._lengths_list = None
        self._tol_l = LENGTH_RTOL * size
        self._local = threading.local()
        self.fallback = True
        return self

    # ------------------------------------------------------------------------------ helpers
    def _tables(self, m: float) -> dict:
        # Cached per scaled min_normal; values are immutable and a race only recomputes them.
        tab = self._tables_m.get(m)
        if tab is None:
            tab = _tables(self.mu, m)
            if len(self._tables_m) < 64:
                self._tables_m[m] = tab
        return tab

    def _check_l(self, l: ArrayLike) -> list[float]:
        try:
            values = [float(v) for v in l]  # type: ignore[union-attr]
        except (TypeError, ValueError, OverflowError):
            raise InvalidInput(f"placement must be a sequence of {self.n} numbers, got {l!r}") from None
        if len(values) != self.n:
            raise InvalidInput(f"placement must have {self.n} coordinates (one per finger), got {len(values)}")
        lengths = self._lengths_list
        tol = self._tol_l
        for i, v in enumerate(values):
            if not math.isfinite(v):
                raise InvalidInput(f"placement coordinates must be finite, got {values}")
            if lengths is not None:
                L = lengths[i]
                if v < -tol or v > L + tol:
                    raise InvalidInput(
                        f"placement l[{i}] = {v:g} is outside edge {self.edges[i]}, whose positions run from 0 to {L:g}"
                    )
                values[i] = 0.0 if v < 0.0 else (L if v > L else v)
        return values

    @staticmethod
    def _check_wrench(wrench: ArrayLike) -> tuple[float, float, float]:
        try:
            wx, wy, wt = (float(v) for v in wrench)  # type: ignore[union-attr]
        except (TypeError, ValueError, OverflowError):
            raise InvalidInput(f"wrench must be three finite numbers (fx, fy, torque), got {wrench!r}") from None
        if not (math.isfinite(wx) and math.isfinite(wy) and math.isfinite(wt)):
            raise InvalidInput(f"wrench must be three finite numbers (fx, fy, torque), got {wrench!r}")
        return wx, wy, wt

    # ------------------------------------------------------------------------------ one placement
    def solve(self, l: ArrayLike, wrench: ArrayLike = (0.0, 0.0, 0.0), *, warm_start: bool = True) -> ForceSolution:
        """Minimum-norm forces at one placement ``l`` (lowest latency; plain-float arithmetic).

        Parameters
        ----------
        l
            ``(n,)`` finger positions along their edges (eq. 9).
        wrench
            External wrench ``(w_x, w_y, w_tau)``, the torque about the origin.
        warm_start
            Try the previous call's active set first (one 3 x 3 solve when it still holds).

        Returns
        -------
        ForceSolution
        """
        values = self._check_l(l)
        w = self._check_wrench(wrench)
        M, b, m = _scale_wrench(w, self._c, self.size, self.min_normal)
        n = self.n
        if M == 0.0:
            return ForceSolution(
                True, np.zeros((n, 2)), 0.0, dict.fromkeys(RESIDUAL_KEYS, 0.0), STATUS_OPTIMAL, "trivial"
            )
        if not math.isfinite(M):
            return _refusal(n, f"the load's magnitude {M:g} overflows double precision")
        tab = self._tables(m)
        fingers = self._fingers
        alpha = [f[4] + values[i] * f[5] for i, f in enumerate(fingers)]
        local = self._local
        warm = getattr(local, "codes", None) if warm_start else None
        result = residuals = None
        method = "active-set"
        state = (0, 0)
        if warm is not None:
            result = _face_scalar(fingers, alpha, b, m, tab, warm)
            if result is not None:
                residuals = _kkt_scalar(result, fingers, alpha, b, m, tab, warm)
                # the warm active set must be optimal exactly as the iteration would find it
                if residuals[2] <= ACTIVE_SET_ADD_RTOL and residuals[3] <= ACTIVE_SET_ADD_RTOL and max(residuals) <= FORCE_RTOL:
                    codes = warm
                    method = "warm-start"
                else:
                    result = None
        if result is None:
            state = _gi_scalar(fingers, alpha, b, m, tab, warm)
        iterations = state[1]
        if state[0] == 1:
            codes = state[2]
            if iterations == 0 and warm is not None:
                method = "warm-start"
            result = state[3] or _face_scalar(fingers, alpha, b, m, tab, codes)
            if result is not None:
                residuals = _kkt_scalar(result, fingers, alpha, b, m, tab, codes)
                if not max(residuals) <= FORCE_RTOL:
                    result = None
        elif state[0] == 2:
            local.codes = None
            sol = _certify_infeasible(self, alpha, b, m, state[2], iterations)
            if sol is not None:
                return sol
        if result is not None:
            local.codes = codes
            xN, xT = result[1], result[2]
            forces = np.empty((n, 2))
            total = 0.0
            for i, f in enumerate(fingers):
                N, T = xN[i], xT[i]
                forces[i, 0] = M * (N * f[0] + T * f[2])
                forces[i, 1] = M * (N * f[1] + T * f[3])
                total += N * N + T * T
            norm2 = M * M * total  # may overflow to inf while the forces themselves are finite
            if not np.isfinite(forces).all():
                return _refusal(n, f"the forces (about {math.sqrt(total):g} x {M:g}) overflow double precision")
            return ForceSolution(
                True, forces, norm2, dict(zip(RESIDUAL_KEYS, residuals)), STATUS_OPTIMAL, method, False, iterations
            )
        local.codes = None
        return self._fallback_one(values, w, M, b, m, iterations)

    # ------------------------------------------------------------------------------ many placements
    def solve_batch(self, placements: ArrayLike, wrench: ArrayLike = (0.0, 0.0, 0.0)) -> ForceBatch:
        """Minimum-norm forces at many placements, vectorised (no padding, no cross-talk).

        Parameters
        ----------
        placements
            ``(m, n)`` placements.
        wrench
            External wrench ``(w_x, w_y, w_tau)``, the same at every placement.

        Returns
        -------
        ForceBatch
            Each placement's answer is what it would be if solved alone in a batch.
        """
        L = _validate.check_placement_array(placements, self.n)
        if L.ndim != 2:
            raise InvalidInput(f"placements must have shape (m, {self.n}), got {L.shape}")
        if self.lengths is not None:
            tol = self._tol_l
            bad = (L < -tol) | (L > self.lengths + tol)
            if bad.any():
                k, i = np.argwhere(bad)[0]
                raise InvalidInput(
                    f"placement {k}: l[{i}] = {L[k, i]:g} is outside edge {self.edges[i]}, whose positions run "
                    f"from 0 to {self.lengths[i]:g}"
                )
            L = np.clip(L, 0.0, self.lengths)
        w = self._check_wrench(wrench)
        M, b, m = _scale_wrench(w, self._c, self.size, self.min_normal)
        count, n = L.shape
        forces = np.full((count, n, 2), np.nan)
        norm2 = np.full(count, np.nan)
        res = {key: np.full(count, np.nan) for key in (*RESIDUAL_KEYS, "farkas_gap")}
        status = np.full(count, STATUS_OPTIMAL, dtype=object)
        held = np.zeros(count, dtype=bool)
        used_fallback = np.zeros(count, dtype=bool)
        iterations = np.zeros(count, dtype=np.int64)
        reasons: dict[int, str] = {}
        if count == 0 or M == 0.0:
            if count:
                forces[:] = 0.0
                norm2[:] = 0.0
                held[:] = True
                for key in RESIDUAL_KEYS:
                    res[key][:] = 0.0
            return ForceBatch(held, forces, norm2, res, status.astype(str), used_fallback, iterations, reasons)
        if not math.isfinite(M):
            status[:] = STATUS_REFUSED
            return ForceBatch(
                held,
                forces,
                norm2,
                res,
                status.astype(str),
                used_fallback,
                iterations,
                dict.fromkeys(range(count), f"the load's magnitude {M:g} overflows"),
            )
        if count < _SCALAR_BATCH:
            # Tiny batches: the plain-float path (cold, so no placement depends on another).
            for k in range(count):
                sol = self.solve(L[k].tolist(), w, warm_start=False)
                held[k], status[k], used_fallback[k], iterations[k] = sol.held, sol.status, sol.fallback, sol.iterations
                if sol.reason:
                    reasons[k] = sol.reason
                if sol.held:
                    forces[k], norm2[k] = sol.forces, sol.norm2
                    for key in RESIDUAL_KEYS:
                        res[key][k] = sol.residuals[key]
                elif "farkas_gap" in sol.residuals:
                    res["farkas_gap"][k] = sol.residuals["farkas_gap"]
            return ForceBatch(held, forces, norm2, res, status.astype(str), used_fallback, iterations, reasons)
        tab = self._tables(m)
        alpha = self._p[:, None] + L.T * self._sg[:, None]  # (n, count)
        parts = [_solve_arrays(self, alpha[:, s : s + _CHUNK], b, m, tab) for s in range(0, count, _CHUNK)]
        if len(parts) == 1:
            code, xN, xT, kkt, y, farkas, its = parts[0]
        else:
            code = np.concatenate([p[0] for p in parts])
            xN = np.concatenate([p[1] for p in parts], axis=1)
            xT = np.concatenate([p[2] for p in parts], axis=1)
            kkt = [np.concatenate([p[3][j] for p in parts]) for j in range(len(RESIDUAL_KEYS))]
            farkas = np.concatenate([p[5] for p in parts])
            its = np.concatenate([p[6] for p in parts])
        iterations[:] = its
        ok = code == 1
        if ok.any():
            f = M * (xN[:, ok, None] * self.normals[:, None, :] + xT[:, ok, None] * self.tangents[:, None, :])
            forces[ok] = f.transpose(1, 0, 2)
            norm2[ok] = M * M * (xN[:, ok] ** 2 + xT[:, ok] ** 2).sum(axis=0)
            for key, value in zip(RESIDUAL_KEYS, kkt, strict=True):
                res[key][ok] = value[ok]
            held[ok] = True
            over = ok & ~np.isfinite(forces).reshape(count, -1).all(axis=1)
            for k in np.flatnonzero(over):
                forces[k] = np.nan
                norm2[k] = np.nan
                held[k] = False
                status[k] = STATUS_REFUSED
                reasons[int(k)] = "the forces overflow double precision"
        infeasible = code == 2
        status[infeasible] = STATUS_INFEASIBLE
        res["farkas_gap"][infeasible] = farkas[infeasible]
        for k in np.flatnonzero(code == 3):
            sol = self._fallback_one(list(L[k]), w, M, b, m, int(its[k]))
            used_fallback[k] = True
            reasons[int(k)] = sol.reason
            status[k] = sol.status
            held[k] = sol.held
            iterations[k] = sol.iterations
            if sol.held:
                forces[k] = sol.forces
                norm2[k] = sol.norm2
                for key in RESIDUAL_KEYS:
                    res[key][k] = sol.residuals[key]
            elif "farkas_gap" in sol.residuals:
                res["farkas_gap"][k] = sol.residuals["farkas_gap"]
        return ForceBatch(held, forces, norm2, res, status.astype(str), used_fallback, iterations, reasons)

    # ------------------------------------------------------------------------------ fallback
    def _fallback_one(self, values, w, M, b, m, iterations) -> ForceSolution:
        """External QP (Clarabel, then DAQP) and LP (HiGHS), re-certified by the fast path's checks."""
        n = self.n
        if not self.fallback:
            return _refusal(
                n,
                "the exact active-set method could not certify an answer (degenerate active set) and fallback=False",
                STATUS_UNCERTIFIED,
            )
        return _fallback_solve(self, values, M, b, m, iterations)


def _scaled_problem(solver: ForceSolver, alpha, b, m):
    """The scaled QP over ``x = (N_1, T_1, ...)``: ``A x = b``, ``C x >= d`` (dense, for backends)."""
    n = solver.n
    mu = solver.mu
    k = math.sqrt(1.0 + mu * mu)
    A = np.zeros((3, 2 * n))
    for i, f in enumerate(solver._fingers):
        A[:, 2 * i] = (f[0], f[1], alpha[i])
        A[:, 2 * i + 1] = (f[2], f[3], f[6])
    rows, rhs, eq_rows = [], [], []
    for i in range(n):
        row = np.zeros(2 * n)
        row[2 * i] = 1.0
        rows.append(row)
        rhs.append(m)
        if mu > 0:
            for sign in (-1.0, 1.0):
                row = np.zeros(2 * n)
                row[2 * i], row[2 * i + 1] = mu / k, sign / k
                rows.append(row)
                rhs.append(0.0)
        else:
            row = np.zeros(2 * n)
            row[2 * i + 1] = 1.0
            eq_rows.append(row)
    A_full = np.vstack([A, *eq_rows]) if eq_rows else A
    b_full = np.concatenate([np.asarray(b, dtype=float), np.zeros(len(eq_rows))])
    return A_full, b_full, np.array(rows), np.array(rhs)


def _codes_from_x(x, m, mu, scale):
    """Active pattern read off a backend's answer (half-planes within ``POLISH_ACTIVE_RTOL`` of binding)."""
    k = math.sqrt(1.0 + mu * mu)
    codes = []
    tol = POLISH_ACTIVE_RTOL * scale
    for i in range(len(x) // 2):
        N, T = x[2 * i], x[2 * i + 1]
        code = 1 if N - m <= tol else 0
        if mu > 0:
            if (mu * N - T) / k <= tol:
                code |= 2
            if (mu * N + T) / k <= tol:
                code |= 4
            if code == 7:  # the apex with m = 0: two of the three rows suffice
                code = 6
            if code in (3, 5) and m == 0.0:
                code = 6
        codes.append(code)
    return codes


def _face_lstsq(fingers, alpha, b, m, tab, codes):
    """:func:`_face_scalar` for a singular 3 x 3 system (degenerate faces): least-squares ``lam``."""
    J = _jacobian_scalar(fingers, alpha, tab, codes)
    O = tab["O"]
    rhs = list(b)
    for i, f in enumerate(fingers):
        oN, oT = O[codes[i]]
        rhs[0] -= f[0] * oN + f[2] * oT
        rhs[1] -= f[1] * oN + f[3] * oT
        rhs[2] -= alpha[i] * oN + f[6] * oT
    J00, J01, J02, J11, J12, J22 = J
    lam = np.linalg.lstsq(np.array([[J00, J01, J02], [J01, J11, J12], [J02, J12, J22]]), np.array(rhs), rcond=1e-12)[0]
    l0, l1, l2 = (float(v) for v in lam)
    K = tab["K"]
    xN, xT = [], []
    for i, f in enumerate(fingers):
        kind = K[codes[i]]
        oN, oT = O[codes[i]]
        zN = f[0] * l0 + f[1] * l1 + alpha[i] * l2
        zT = f[2] * l0 + f[3] * l1 + f[6] * l2
        if kind[0] == 0:
            xN.append(zN)
            xT.append(zT)
        elif kind[0] == 1:
            eN, eT = kind[1]
            s = eN * zN + eT * zT
            xN.append(oN + eN * s)
            xT.append(oT + eT * s)
        else:
            xN.append(oN)
            xT.append(oT)
    return (l0, l1, l2), xN, xT


def _fallback_solve(solver: ForceSolver, values, M, b, m, iterations) -> ForceSolution:
    """Graspregion's QP chain, then its LP chain for a Farkas vector; every answer re-certified here.

    A backend's answer only serves to guess the active set: the face is re-solved exactly and its
    KKT residuals checked as on the fast path. Infeasibility is decided by an LP for the Farkas
    vector, ``max b.y - m sum rho_i`` s.t. ``rho_i >= a_i.y +- mu b_i.y``, ``rho_i <= 0``,
    ``|y|_inf <= 1``, whose answer is then checked by :func:`farkas_check`. The fallback is
    recorded (:func:`graspregion.fallback_log`) and warned about.
    """
    n = solver.n
    fingers = solver._fingers
    alpha = [f[4] + values[i] * f[5] for i, f in enumerate(fingers)]
    tab = solver._tables(m)
    A, bb, C, d = _scaled_problem(solver, alpha, b, m)
    failures: list[str] = []

    def certified(name: str) -> ForceSolution:
        # The backend's answer, polished on its active set and checked with multipliers found by
        # bounded least squares: a degenerate active set (rank-deficient equalities, several
        # multipliers fitting) cannot then make a true optimum look uncertified.
        identity, zero = np.eye(2 * n), np.zeros(2 * n)
        x, _, _ = run_qp(name, identity, zero, -C, -d, A, bb)
        x = polish(identity, zero, -C, -d, A, bb, x, 1.0)
        checked = qp_residuals(identity, zero, -C, -d, A, bb, x)
        scale = max(1.0, float(np.abs(x).max()))
        if not checked.within(FORCE_RTOL, scale):
            raise SolverError(
                name, f"uncertified (residuals {checked.primal:.2g}, {checked.dual:.2g}, {checked.gap:.2g})"
            )
        xN, xT = x[0::2], x[1::2]
        forces = np.array(
            [[M * (xN[i] * f[0] + xT[i] * f[2]), M * (xN[i] * f[1] + xT[i] * f[3])] for i, f in enumerate(fingers)]
        )
        norm2 = M * M * float(x @ x)
        equality = float(np.max(np.abs(A @ x - bb), initial=0.0)) / scale
        cone = float(np.max(d - C @ x, initial=0.0)) / scale
        residuals = {
            "stationarity": checked.dual / scale,
            "equality": equality,
            "cone": cone,
            "dual": 0.0,
            "complementarity": checked.gap / (scale * scale),
        }
        return ForceSolution(
            True,
            forces,
            norm2,
            residuals,
            STATUS_OPTIMAL,
            f"fallback:{name}",
            True,
            iterations,
            None,
            "the exact active-set method could not certify an answer (degenerate active set)",
        )

    try:
        answer, _ = with_fallbacks("qp", None, certified, label="minimum-norm force QP")
        note_fallback("minimum-norm force QP", (("active-set", "uncertified"),), answer.method.split(":", 1)[1])
        return answer
    except SolverError as exn:
        failures.append(str(exn))
    mu = solver.mu
    ub_rows, ub_rhs = [], []
    for i, f in enumerate(fingers):
        a = np.array([f[0], f[1], alpha[i]])
        t = np.array([f[2], f[3], f[6]])
        for sign in (1.0, -1.0) if mu > 0 else (1.0,):
            row = np.zeros(3 + n)
            row[:3] = a + sign * mu * t
            row[3 + i] = -1.0
            ub_rows.append(row)
            ub_rhs.append(0.0)
    # |y|_inf <= 1 and rho <= 0, as rows.
    for k in range(3):
        for sign in (1.0, -1.0):
            row = np.zeros(3 + n)
            row[k] = sign
            ub_rows.append(row)
            ub_rhs.append(1.0)
    for i in range(n):
        row = np.zeros(3 + n)
        row[3 + i] = 1.0
        ub_rows.append(row)
        ub_rhs.append(0.0)
    cost = np.concatenate([-np.asarray(b, dtype=float), np.full(n, m)])
    try:
        # A vertex solution (simplex) makes the certificate's inequalities hold exactly.
        lp = solve_lp(cost, np.array(ub_rows), np.array(ub_rhs), prefer="highs")
        y = tuple(float(v) for v in lp.x[:3])
        sol = _certify_infeasible(solver, alpha, b, m, y, iterations)
        if sol is not None:
            note_fallback("minimum-norm force QP", (("active-set", "uncertified"),), f"{lp.solver} (Farkas LP)")
            return ForceSolution(
                False,
                sol.forces,
                sol.norm2,
                sol.residuals,
                STATUS_INFEASIBLE,
                f"fallback:{lp.solver}-farkas-lp",
                True,
                iterations,
                sol.certificate,
                "; ".join(failures),
            )
        failures.append(f"Farkas LP ({lp.solver}): best gap {-lp.objective:.3g}, not above {FORCE_RTOL:g}")
    except SolverError as exn:
        failures.append(str(exn))
    out = _refusal(
        n,
        "no certified answer: feasible at most within tolerance, and no backend's answer certified ("
        + "; ".join(failures)
        + ")",
        STATUS_UNCERTIFIED,
    )
    return ForceSolution(
        out.held, out.forces, out.norm2, out.residuals, out.status, "fallback:none", True, iterations, None, out.reason
    )


def _refusal(n: int, reason: str, status: str = STATUS_REFUSED) -> ForceSolution:
    """No answer: ``"refused"`` for magnitudes a float cannot hold, ``"uncertified"`` when nothing certified one."""
    return ForceSolution(False, np.full((n, 2), np.nan), math.nan, {}, status, status, False, 0, None, reason)


# ----------------------------------------------------------------------- scalar (plain-float) path
def _solve3(J00, J01, J02, J11, J12, J22, r0, r1, r2):
    """Solve the symmetric 3 x 3 system by cofactors; None when (relatively) singular."""
    C00 = J11 * J22 - J12 * J12
    C01 = J02 * J12 - J01 * J22
    C02 = J01 * J12 - J02 * J11
    det = J00 * C00 + J01 * C01 + J02 * C02
    big = J00 + J11 + J22  # J is positive semidefinite: its trace bounds every entry
    if not abs(det) > ACTIVE_SET_SINGULAR_RTOL * big * big * big:
        return None
    C11 = J00 * J22 - J02 * J02
    C12 = J01 * J02 - J00 * J12
    C22 = J00 * J11 - J01 * J01
    return (
        (C00 * r0 + C01 * r1 + C02 * r2) / det,
        (C01 * r0 + C11 * r1 + C12 * r2) / det,
        (C02 * r0 + C12 * r1 + C22 * r2) / det,
    )


def _kind(tab, code):
    """(kind, e) of a code's projector: 0 identity, 1 rank one ``e e'``, 2 zero, -1 invalid."""
    return tab["K"][code]


def _contrib_scalar(f, al, kind):
    nx, ny, tx, ty, _, _, q = f
    if kind[0] == 0:
        return (
            nx * nx + tx * tx,
            nx * ny + tx * ty,
            nx * al + tx * q,
            ny * ny + ty * ty,
            ny * al + ty * q,
            al * al + q * q,
        )
    eN, eT = kind[1]
    u0 = eN * nx + eT * tx
    u1 = eN * ny + eT * ty
    u2 = eN * al + eT * q
    return (u0 * u0, u0 * u1, u0 * u2, u1 * u1, u1 * u2, u2 * u2)


def _jacobian_scalar(fingers, alpha, tab, codes):
    K = tab["K"]
    J00 = J01 = J02 = J11 = J12 = J22 = 0.0
    for i, f in enumerate(fingers):
        kind = K[codes[i]]
        if kind[0] == 2:
            continue
        c0, c1, c2, c3, c4, c5 = _contrib_scalar(f, alpha[i], kind)
        J00 += c0
        J01 += c1
        J02 += c2
        J11 += c3
        J12 += c4
        J22 += c5
    return J00, J01, J02, J11, J12, J22


def _face_scalar(fingers, alpha, b, m, tab, codes):
    """Exact minimum of |x|^2 on the face given by ``codes``: (lam, xN, xT) or None if singular."""
    K, O = tab["K"], tab["O"]
    J = _jacobian_scalar(fingers, alpha, tab, codes)
    r0, r1, r2 = b
    for i, f in enumerate(fingers):
        oN, oT = O[codes[i]]
        if oN != 0.0 or oT != 0.0:
            r0 -= f[0] * oN + f[2] * oT
            r1 -= f[1] * oN + f[3] * oT
            r2 -= alpha[i] * oN + f[6] * oT
    lam = _solve3(*J, r0, r1, r2)
    if lam is None:
        return None
    l0, l1, l2 = lam
    xN = []
    xT = []
    for i, f in enumerate(fingers):
        code = codes[i]
        kind = K[code]
        if kind[0] == 0:
            xN.append(f[0] * l0 + f[1] * l1 + alpha[i] * l2)
            xT.append(f[2] * l0 + f[3] * l1 + f[6] * l2)
        elif kind[0] == 1:
            oN, oT = O[code]
            eN, eT = kind[1]
            s = eN * (f[0] * l0 + f[1] * l1 + alpha[i] * l2) + eT * (f[2] * l0 + f[3] * l1 + f[6] * l2)
            xN.append(oN + eN * s)
            xT.append(oT + eT * s)
        else:
            oN, oT = O[code]
            xN.append(oN)
            xT.append(oT)
    return lam, xN, xT


def _kkt_scalar(result, fingers, alpha, b, m, tab, codes):
    """KKT residuals of a face solution ``(stationarity, equality, cone, dual, complementarity)``.

    Each is relative to ``max(1, max |x|)`` (complementarity to its square); the multipliers are
    read off the face solution (``x_i - A_i' lam = sum_j u_j c_j`` over the active half-planes).
    """
    (l0, l1, l2), xN, xT = result
    c, R = tab["c"], tab["R"]
    mu_k, ck = c[1][0], -c[1][1]
    zero_mu = mu_k == 0.0
    scale = 1.0
    e0, e1, e2 = -b[0], -b[1], -b[2]
    stat = cone = dual = comp = 0.0
    for i, f in enumerate(fingers):
        N, T = xN[i], xT[i]
        a = abs(N)
        if a > scale:
            scale = a
        a = abs(T)
        if a > scale:
            scale = a
        e0 += f[0] * N + f[2] * T
        e1 += f[1] * N + f[3] * T
        e2 += alpha[i] * N + f[6] * T
        vN = N - (f[0] * l0 + f[1] * l1 + alpha[i] * l2)
        vT = T - (f[2] * l0 + f[3] * l1 + f[6] * l2)
        code = codes[i]
        s0 = N - m
        if zero_mu:
            s1 = s2 = 0.0
            if abs(T) > cone:
                cone = abs(T)
        else:
            s1 = mu_k * N - ck * T
            s2 = mu_k * N + ck * T
        if code:
            rows = R[code]
            u0 = rows[0][0] * vN + rows[0][1] * vT
            u1 = rows[1][0] * vN + rows[1][1] * vT
            u2 = rows[2][0] * vN + rows[2][1] * vT
            # v - sum u_j c_j  (c0 = (1, 0), c1 = (mu, -1)/k, c2 = (mu, 1)/k)
            sN = vN - u0 - mu_k * (u1 + u2)
            sT = 0.0 if zero_mu else vT + ck * (u1 - u2)
            low = min(u0, u1, u2)
            if -low > dual:
                dual = -low
            s = max(abs(u0 * s0), abs(u1 * s1), abs(u2 * s2))
            if s > comp:
                comp = s
        else:
            sN = vN
            sT = 0.0 if zero_mu else vT
        s = max(abs(sN), abs(sT))
        if s > stat:
            stat = s
        low = min(s0, s1, s2)
        if -low > cone:
            cone = -low
    eq = max(abs(e0), abs(e1), abs(e2))
    return stat / scale, eq / scale, cone / scale, dual / scale, comp / (scale * scale)


def _gi_scalar(fingers, alpha, b, m, tab, warm=None):
    """Goldfarb-Idnani in plain floats. Returns (status, iterations, codes or farkas y).

    status 1: optimal active set ``codes``; 2: infeasible with candidate Farkas vector; 3: failed.
    Half-planes are scanned in the same (row-major) order as the vectorised path.
    """
    n = len(fingers)
    K, R, c = tab["K"], tab["R"], tab["c"]
    mu_k, ck = c[1][0], -c[1][1]
    rows = 1 if mu_k == 0.0 else 3
    u = None
    if warm is not None:
        # A dual-feasible face (multipliers >= 0) is a valid starting state of the iteration.
        codes = list(warm)
        start = _face_scalar(fingers, alpha, b, m, tab, codes)
        if start is not None:
            (l0, l1, l2), xN, xT = start
            u = []
            for i, f in enumerate(fingers):
                Rc = R[codes[i]]
                vN = xN[i] - (f[0] * l0 + f[1] * l1 + alpha[i] * l2)
                vT = xT[i] - (f[2] * l0 + f[3] * l1 + f[6] * l2)
                ui = [Rc[j][0] * vN + Rc[j][1] * vT for j in range(3)]
                if min(ui) < 0.0:
                    u = None
                    break
                u.append(ui)
    if u is None:
        codes = [0] * n
        start = _face_scalar(fingers, alpha, b, m, tab, codes)
        if start is None:
            return 3, 0, None
        xN, xT = start[1], start[2]
        u = [[0.0, 0.0, 0.0] for _ in range(n)]
    cache = [{} for _ in range(n)]
    rng = range(n)
    pk = -1
    pj = 0
    for it in range(1, _MAX_ITER + 1):
        if pk < 0:
            scale = 1.0
            for i in rng:
                a = xN[i]
                if a > scale or -a > scale:
                    scale = abs(a)
                a = xT[i]
                if a > scale or -a > scale:
                    scale = abs(a)
            worst = -ACTIVE_SET_ADD_RTOL * scale
            for j in range(rows):
                bit = 1 << j
                cN, cT = c[j]
                d = m if j == 0 else 0.0
                for i in rng:
                    if not codes[i] & bit:
                        s = cN * xN[i] + cT * xT[i] - d
                        if s < worst:
                            worst, pk, pj = s, i, j
            if pk < 0:
                return 1, it - 1, codes, (start if it == 1 else None)
        cN, cT = c[pj]
        J00 = J01 = J02 = J11 = J12 = J22 = 0.0
        for i in rng:
            code = codes[i]
            kind = K[code]
            if kind[0] == 2:
                continue
            con = cache[i].get(code)
            if con is None:
                con = cache[i][code] = _contrib_scalar(fingers[i], alpha[i], kind)
            J00 += con[0]
            J01 += con[1]
            J02 += con[2]
            J11 += con[3]
            J12 += con[4]
            J22 += con[5]
        kind = K[codes[pk]]
        if kind[0] == 0:
            qN, qT = cN, cT
        elif kind[0] == 1:
            eN, eT = kind[1]
            s = eN * cN + eT * cT
            qN, qT = eN * s, eT * s
        else:
            qN = qT = 0.0
        f = fingers[pk]
        th = _solve3(
            J00, J01, J02, J11, J12, J22, f[0] * qN + f[2] * qT, f[1] * qN + f[3] * qT, alpha[pk] * qN + f[6] * qT
        )
        if th is None:
            return 3, it, None
        t0, t1_, t2_ = th
        zN = [0.0] * n
        zT = [0.0] * n
        rr = [None] * n
        zz = 0.0
        t1 = math.inf
        block = None
        for i in rng:
            g = fingers[i]
            wN = -(g[0] * t0 + g[1] * t1_ + alpha[i] * t2_)
            wT = -(g[2] * t0 + g[3] * t1_ + g[6] * t2_)
            if i == pk:
                wN += cN
                wT += cT
            code = codes[i]
            kind = K[code]
            if kind[0] == 0:
                zN[i], zT[i] = wN, wT
                zz += wN * wN + wT * wT
                continue
            if kind[0] == 1:
                eN, eT = kind[1]
                s = eN * wN + eT * wT
                a, bb = eN * s, eT * s
                zN[i], zT[i] = a, bb
                zz += a * a + bb * bb
                vN, vT = wN - a, wT - bb
            else:
                vN, vT = wN, wT
            Rc = R[code]
            ri = (Rc[0][0] * vN + Rc[0][1] * vT, Rc[1][0] * vN + Rc[1][1] * vT, Rc[2][0] * vN + Rc[2][1] * vT)
            rr[i] = ri
            ui = u[i]
            for j in range(3):
                if ri[j] > 0.0 and code >> j & 1:
                    ratio = ui[j] / ri[j]
                    if ratio < t1 or ratio == t1 and block is not None and j * n + i < block[1] * n + block[0]:
                        t1, block = ratio, (i, j)
        dependent = zz <= ACTIVE_SET_DEPENDENT_RTOL
        if dependent:
            if block is None:
                # Farkas: c_p = sum r_j c_j + A' theta with r_j <= 0 -> y = -theta.
                return 2, it, (-t0, -t1_, -t2_)
            t = t1
        else:
            sp = cN * xN[pk] + cT * xT[pk] - (m if pj == 0 else 0.0)
            t2 = -sp / zz
            t = t2 if t2 <= t1 else t1
            for i in rng:
                xN[i] += t * zN[i]
                xT[i] += t * zT[i]
        for i in rng:
            ri = rr[i]
            if ri is not None:
                ui = u[i]
                code = codes[i]
                for j in range(3):
                    if code >> j & 1:
                        ui[j] -= t * ri[j]
        u[pk][pj] += t
        if not dependent and t == t2:
            codes[pk] |= 1 << pj
            pk = -1
        else:
            i, j = block
            codes[i] &= ~(1 << j)
            u[i][j] = 0.0
    return 3, _MAX_ITER, None


def farkas_check(fingers, alpha, b, m, mu, y):
    """``(gap / |y|_1, max rho_i / |y|_1)`` for a candidate Farkas vector ``y`` (see module doc)."""
    y0, y1, y2 = y
    norm = abs(y0) + abs(y1) + abs(y2)
    if not norm > 0.0 or not math.isfinite(norm):
        return -math.inf, math.inf
    y0, y1, y2 = y0 / norm, y1 / norm, y2 / norm
    total = 0.0
    worst = -math.inf
    for i, f in enumerate(fingers):
        rho = f[0] * y0 + f[1] * y1 + alpha[i] * y2 + mu * abs(f[2] * y0 + f[3] * y1 + f[6] * y2)
        total += rho
        if rho > worst:
            worst = rho
    gap = b[0] * y0 + b[1] * y1 + b[2] * y2 - m * total
    return gap, worst


def _certify_infeasible(solver, alpha, b, m, y, iterations):
    gap, recession = farkas_check(solver._fingers, alpha, b, m, solver.mu, y)
    if gap > FORCE_RTOL and recession <= FARKAS_RECESSION_RTOL:
        norm = abs(y[0]) + abs(y[1]) + abs(y[2])
        return ForceSolution(
            False,
            np.full((solver.n, 2), np.nan),
            math.nan,
            {"farkas_gap": gap, "farkas_recession": max(recession, 0.0)},
            STATUS_INFEASIBLE,
            "active-set",
            False,
            iterations,
            np.array(y) / norm,
        )
    return None


# ----------------------------------------------------------------------------- vectorised path
def _solve3v(J, r):
    J00, J01, J02, J11, J12, J22 = J
    C00 = J11 * J22 - J12 * J12
    C01 = J02 * J12 - J01 * J22
    C02 = J01 * J12 - J02 * J11
    det = J00 * C00 + J01 * C01 + J02 * C02
    big = J00 + J11 + J22  # J is positive semidefinite: its trace bounds every entry
    singular = ~(abs(det) > ACTIVE_SET_SINGULAR_RTOL * big * big * big)
    det = np.where(singular, 1.0, det)
    C11 = J00 * J22 - J02 * J02
    C12 = J01 * J02 - J00 * J12
    C22 = J00 * J11 - J01 * J01
    r0, r1, r2 = r
    return (
        (C00 * r0 + C01 * r1 + C02 * r2) / det,
        (C01 * r0 + C11 * r1 + C12 * r2) / det,
        (C02 * r0 + C12 * r1 + C22 * r2) / det,
    ), singular


class _Geo:
    """Per-placement data of a sub-batch, finger-major: constants ``(n, 1)``, ``al`` ``(n, k)``."""

    __slots__ = ("nx", "ny", "tx", "ty", "q", "al")

    def __init__(self, solver: ForceSolver, al: NDArray[np.float64]) -> None:
        self.nx, self.ny, self.tx, self.ty, self.q = solver._columns
        self.al = al


def _jacobian_v(g: _Geo, pNN, pNT, pTT):
    nx, ny, tx, ty, q, al = g.nx, g.ny, g.tx, g.ty, g.q, g.al
    # Same operation order as _jacobian_scalar, summed over fingers in order.
    t00 = pNN * nx * nx + 2.0 * pNT * nx * tx + pTT * tx * tx
    t01 = pNN * nx * ny + pNT * (nx * ty + tx * ny) + pTT * tx * ty
    t02 = pNN * nx * al + pNT * (nx * q + tx * al) + pTT * tx * q
    t11 = pNN * ny * ny + 2.0 * pNT * ny * ty + pTT * ty * ty
    t12 = pNN * ny * al + pNT * (ny * q + ty * al) + pTT * ty * q
    t22 = pNN * al * al + 2.0 * pNT * al * q + pTT * q * q
    return tuple(_rowsum(t) for t in (t00, t01, t02, t11, t12, t22))


def _rowsum(t):
    acc = 0.0 + t[0]
    for i in range(1, len(t)):
        acc = acc + t[i]
    return acc


def _contributions(g: _Geo, tab_arr):
    """``A_i P_code A_i'`` for every finger, code and placement: ``(6, 8 * n * k)`` flat, code-major."""
    PNN, PNT, PTT = tab_arr["PNN"], tab_arr["PNT"], tab_arr["PTT"]
    n, k = g.al.shape
    out = np.zeros((6, 8, n, k))
    for code in range(8):
        if not (PNN[code] == PNN[code]) or (PNN[code] == 0.0 and PNT[code] == 0.0 and PTT[code] == 0.0):
            continue
        J = _jacobian_terms(g, PNN[code], PNT[code], PTT[code])
        for e in range(6):
            out[e, code] = J[e]
    return out.reshape(6, -1)


def _jacobian_terms(g: _Geo, pNN, pNT, pTT):
    nx, ny, tx, ty, q, al = g.nx, g.ny, g.tx, g.ty, g.q, g.al
    return (
        pNN * nx * nx + 2.0 * pNT * nx * tx + pTT * tx * tx,
        pNN * nx * ny + pNT * (nx * ty + tx * ny) + pTT * tx * ty,
        pNN * nx * al + pNT * (nx * q + tx * al) + pTT * tx * q,
        pNN * ny * ny + 2.0 * pNT * ny * ty + pTT * ty * ty,
        pNN * ny * al + pNT * (ny * q + ty * al) + pTT * ty * q,
        pNN * al * al + 2.0 * pNT * al * q + pTT * q * q,
    )


def _face_v(g: _Geo, b, tab_arr, codes):
    """Vectorised :func:`_face_scalar`: (lam, xN, xT, singular)."""
    PNN, PNT, PTT, ON, OT = tab_arr["PNN"], tab_arr["PNT"], tab_arr["PTT"], tab_arr["ON"], tab_arr["OT"]
    pNN, pNT, pTT, oN, oT = PNN[codes], PNT[codes], PTT[codes], ON[codes], OT[codes]
    J = _jacobian_v(g, pNN, pNT, pTT)
    k = codes.shape[1]
    r0 = np.full(k, b[0])
    r1 = np.full(k, b[1])
    r2 = np.full(k, b[2])
    for i in range(codes.shape[0]):
        # subtract only where the offset is nonzero (identical to the scalar path's branch)
        d0 = g.nx[i] * oN[i] + g.tx[i] * oT[i]
        d1 = g.ny[i] * oN[i] + g.ty[i] * oT[i]
        d2 = g.al[i] * oN[i] + g.q[i] * oT[i]
        nz = (oN[i] != 0.0) | (oT[i] != 0.0)
        r0 = np.where(nz, r0 - d0, r0)
        r1 = np.where(nz, r1 - d1, r1)
        r2 = np.where(nz, r2 - d2, r2)
    (l0, l1, l2), singular = _solve3v(J, (r0, r1, r2))
    zN = g.nx * l0 + g.ny * l1 + g.al * l2
    zT = g.tx * l0 + g.ty * l1 + g.q * l2
    xN = oN + pNN * zN + pNT * zT
    xT = oT + pNT * zN + pTT * zT
    return (l0, l1, l2), xN, xT, singular


def _tab_arrays(tab):
    P, O, R = tab["P"], tab["O"], tab["R"]
    arr = {
        "PNN": np.array([p[0] for p in P]),
        "PNT": np.array([p[1] for p in P]),
        "PTT": np.array([p[2] for p in P]),
        "ON": np.array([o[0] for o in O]),
        "OT": np.array([o[1] for o in O]),
    }
    for j in range(3):
        arr[f"R{j}N"] = np.array([r[j][0] for r in R])
        arr[f"R{j}T"] = np.array([r[j][1] for r in R])
    return arr


def _kkt_v(g: _Geo, b, m, tab, tab_arr, codes, lam, xN, xT):
    """Vectorised :func:`_kkt_scalar` (non-strict): residual arrays and acceptance mask."""
    c = tab["c"]
    mu_k, ck = c[1][0], -c[1][1]
    zero_mu = mu_k == 0.0
    l0, l1, l2 = lam
    scale = np.maximum(1.0, np.maximum(abs(xN).max(axis=0), abs(xT).max(axis=0)))
    e0 = _rowsum(g.nx * xN + g.tx * xT) - b[0]
    e1 = _rowsum(g.ny * xN + g.ty * xT) - b[1]
    e2 = _rowsum(g.al * xN + g.q * xT) - b[2]
    zN = g.nx * l0 + g.ny * l1 + g.al * l2
    zT = g.tx * l0 + g.ty * l1 + g.q * l2
    vN, vT = xN - zN, xT - zT
    u = [tab_arr[f"R{j}N"][codes] * vN + tab_arr[f"R{j}T"][codes] * vT for j in range(3)]
    sN = vN - u[0] - mu_k * (u[1] + u[2])
    sT = np.zeros_like(vT) if zero_mu else vT + ck * (u[1] - u[2])
    stat = np.maximum(abs(sN), abs(sT)).max(axis=0)
    s0 = xN - m
    if zero_mu:
        s1 = s2 = np.zeros_like(xN)
        cone = np.maximum(-np.minimum(s0, 0.0), abs(xT)).max(axis=0)
    else:
        s1 = mu_k * xN - ck * xT
        s2 = mu_k * xN + ck * xT
        cone = np.maximum(-np.minimum(np.minimum(s0, s1), s2), 0.0).max(axis=0)
    dual = np.maximum(-np.minimum(np.minimum(u[0], u[1]), u[2]), 0.0).max(axis=0)
    comp = np.maximum(np.maximum(abs(u[0] * s0), abs(u[1] * s1)), abs(u[2] * s2)).max(axis=0)
    eq = np.maximum(np.maximum(abs(e0), abs(e1)), abs(e2))
    res = (stat / scale, eq / scale, cone / scale, dual / scale, comp / (scale * scale))
    ok = np.ones(len(scale), dtype=bool)
    for r in res:
        ok &= r <= FORCE_RTOL
    return res, ok


def _solve_arrays(solver: ForceSolver, alpha, b, m, tab):
    """Goldfarb-Idnani in lockstep over the columns of ``alpha`` ``(n, count)``.

    State arrays are finger-major ``(n, k)`` (or ``(3, n, k)`` per half-plane) over the ``k``
    placements still running; finished placements leave the working set, so each placement's
    arithmetic is exactly what it would be alone.

    Returns ``(code, xN, xT, kkt, y, farkas_gap, iterations)`` with code 1 optimal (certified),
    2 infeasible (certified), 3 needs the fallback.
    """
    n, count = alpha.shape
    tab_arr = _tab_arrays(tab)
    c = tab["c"]
    mu_k, ck = c[1][0], -c[1][1]
    zero_mu = mu_k == 0.0
    rowN = np.array([c[0][0], c[1][0], c[2][0]])
    rowT = np.array([c[0][1], c[1][1], c[2][1]])
    rowN3, rowT3 = rowN[:, None, None], rowT[:, None, None]
    rowd3 = np.array([m, 0.0, 0.0])[:, None, None]
    PNN, PNT, PTT = tab_arr["PNN"], tab_arr["PNT"], tab_arr["PTT"]
    RN = np.stack([tab_arr[f"R{j}N"] for j in range(3)])  # (3, 8)
    RT = np.stack([tab_arr[f"R{j}T"] for j in range(3)])
    RN = np.nan_to_num(RN)
    RT = np.nan_to_num(RT)
    bits = np.array([1, 2, 4])[:, None, None]
    invalid = np.array([False, zero_mu, zero_mu])[:, None, None]
    status = np.zeros(count, dtype=np.int64)
    iterations = np.zeros(count, dtype=np.int64)
    y_all = np.full((3, count), np.nan)
    gap_all = np.full(count, np.nan)
    codes_all = np.zeros((n, count), dtype=np.int64)

    g = _Geo(solver, alpha)
    nx, ny, tx, ty, q = g.nx, g.ny, g.tx, g.ty, g.q
    contrib = _contributions(g, tab_arr)
    _, xN, xT, singular = _face_v(g, b, tab_arr, codes_all)
    status[singular] = 3
    run = np.flatnonzero(~singular)
    xN, xT = xN[:, run], xT[:, run]
    codes = codes_all[:, run]
    u = np.zeros((3, n, len(run)))
    pk = np.full(len(run), -1)
    pj = np.zeros(len(run), dtype=np.int64)
    al = alpha[:, run]
    fin = np.arange(n)[:, None]
    fin_off = fin * count
    for it in range(1, _MAX_ITER + 1):
        if not len(run):
            break
        k = len(run)
        # ---- choose the most violated half-plane where none is in progress (j-major order)
        need = pk < 0
        if need.any():
            act = (codes & bits).astype(bool) | invalid
            s = np.where(act, np.inf, rowN3 * xN + rowT3 * xT - rowd3).reshape(3 * n, k)
            best = s.argmin(axis=0)
            worst = s[best, np.arange(k)]
            scale = np.maximum(1.0, np.maximum(abs(xN).max(axis=0), abs(xT).max(axis=0)))
            violated = worst < -ACTIVE_SET_ADD_RTOL * scale
            done = need & ~violated
            newp = need & violated
            pk = np.where(newp, best % n, pk)
            pj = np.where(newp, best // n, pj)
            if done.any():
                fin_run = run[done]
                status[fin_run] = 1
                iterations[fin_run] = it - 1
                codes_all[:, fin_run] = codes[:, done]
                keep = ~done
                run, xN, xT, codes, u, pk, pj, al = (
                    run[keep],
                    xN[:, keep],
                    xT[:, keep],
                    codes[:, keep],
                    u[:, :, keep],
                    pk[keep],
                    pj[keep],
                    al[:, keep],
                )
                k = len(run)
                if not k:
                    break
        cols = np.arange(k)
        J = contrib.take(codes * (n * count) + fin_off + run, axis=1).sum(axis=1)  # (6, k)
        pNN, pNT, pTT = PNN[codes], PNT[codes], PTT[codes]
        cN, cT = rowN[pj], rowT[pj]
        kNN, kNT, kTT = pNN[pk, cols], pNT[pk, cols], pTT[pk, cols]
        qN = kNN * cN + kNT * cT
        qT = kNT * cN + kTT * cT
        pk0 = pk[None, :]
        (t0, t1_, t2_), sing = _solve3v(
            J, (nx[pk, 0] * qN + tx[pk, 0] * qT, ny[pk, 0] * qN + ty[pk, 0] * qT, al[pk, cols] * qN + q[pk, 0] * qT)
        )
        wN = -(nx * t0 + ny * t1_ + al * t2_)
        wT = -(tx * t0 + ty * t1_ + q * t2_)
        wN[pk, cols] += cN
        wT[pk, cols] += cT
        zN = pNN * wN + pNT * wT
        zT = pNT * wN + pTT * wT
        zz = (zN * zN + zT * zT).sum(axis=0)
        vN, vT = wN - zN, wT - zT
        r = RN[:, codes] * vN + RT[:, codes] * vT  # (3, n, k), zero on inactive rows
        pos = r > 0.0
        ratio = np.where(pos, u / np.where(pos, r, 1.0), np.inf).reshape(3 * n, k)
        bidx = ratio.argmin(axis=0)
        t1 = ratio[bidx, cols]
        dependent = zz <= ACTIVE_SET_DEPENDENT_RTOL
        infeasible = dependent & ~(t1 < np.inf)
        sp = rowN[pj] * xN[pk, cols] + rowT[pj] * xT[pk, cols] - rowd3[pj, 0, 0]
        t2 = np.where(dependent, np.inf, -sp / np.where(dependent, 1.0, zz))
        full = ~dependent & (t2 <= t1)
        t = np.where(full, t2, np.where(infeasible, 0.0, t1))
        tm = np.where(dependent, 0.0, t)
        xN = xN + tm * zN
        xT = xT + tm * zT
        u -= t * r
        u[pj, pk, cols] += t
        # add p (full step) or drop the blocking constraint (partial step)
        addm = full
        codes[pk[addm], cols[addm]] |= 1 << pj[addm]
        dropm = ~full & ~infeasible
        bi, bj = bidx[dropm] % n, bidx[dropm] // n
        codes[bi, cols[dropm]] &= ~(1 << bj)
        u[bj, bi, cols[dropm]] = 0.0
        pk = np.where(addm, -1, pk)
        stop = infeasible | sing
        if stop.any():
            sel = infeasible & ~sing
            where = run[sel]
            y_all[:, where] = -np.array([t0[sel], t1_[sel], t2_[sel]])
            status[where] = 2
            status[run[sing]] = 3
            iterations[run[stop]] = it
            keep = ~stop
            run, xN, xT, codes, u, pk, pj, al = (
                run[keep],
                xN[:, keep],
                xT[:, keep],
                codes[:, keep],
                u[:, :, keep],
                pk[keep],
                pj[keep],
                al[:, keep],
            )
        del pk0
    if len(run):
        status[run] = 3
        iterations[run] = _MAX_ITER

    # ---- certify: exact face solve and KKT residuals for the optimal ones
    kkt = [np.full(count, np.nan) for _ in RESIDUAL_KEYS]
    xN_all = np.full((n, count), np.nan)
    xT_all = np.full((n, count), np.nan)
    opt = np.flatnonzero(status == 1)
    if len(opt):
        g = _Geo(solver, alpha[:, opt])
        lam, xNo, xTo, sing = _face_v(g, b, tab_arr, codes_all[:, opt])
        res, ok = _kkt_v(g, b, m, tab, tab_arr, codes_all[:, opt], lam, xNo, xTo)
        ok &= ~sing
        xN_all[:, opt] = xNo
        xT_all[:, opt] = xTo
        for dst, src in zip(kkt, res, strict=True):
            dst[opt] = src
        status[opt[~ok]] = 3
    inf = np.flatnonzero(status == 2)
    if len(inf):
        y = y_all[:, inf]
        norm = abs(y).sum(axis=0)
        y = y / norm
        a = alpha[:, inf]
        nxc, nyc = solver.normals[:, 0][:, None], solver.normals[:, 1][:, None]
        txc, tyc, qc = solver.tangents[:, 0][:, None], solver.tangents[:, 1][:, None], solver._q[:, None]
        rho = nxc * y[0] + nyc * y[1] + a * y[2] + solver.mu * abs(txc * y[0] + tyc * y[1] + qc * y[2])
        gap = b[0] * y[0] + b[1] * y[1] + b[2] * y[2] - m * _rowsum(rho)
        good = (gap > FORCE_RTOL) & (rho.max(axis=0) <= FARKAS_RECESSION_RTOL) & np.isfinite(norm)
        gap_all[inf] = gap
        y_all[:, inf] = y
        status[inf[~good]] = 3
    return status, xN_all, xT_all, kkt, y_all, gap_all, iterations


# ------------------------------------------------------------------------- single-call entry point
def solve_forces(
    polygon: Any,
    edges: Sequence[int],
    l: ArrayLike,
    mu: float,
    *,
    wrench: ArrayLike = (0.0, 0.0, 0.0),
    min_normal: float = 1.0,
) -> ForceSolution:
    """Minimum-norm forces at one placement, certified, with every input checked: one cold solve.

    What :func:`graspregion.min_norm_forces` calls. The checks are those of the package (same
    exceptions and messages), done in plain floats, and the per-finger data are built in plain
    floats too, so a call costs one cold active-set solve plus a few microseconds.

    Parameters
    ----------
    polygon, edges, l, mu, wrench, min_normal
        As for :func:`graspregion.min_norm_forces`.

    Returns
    -------
    ForceSolution
        ``held`` False, with a Farkas certificate, where no forces hold the object.

    Raises
    ------
    InvalidInput
        For invalid inputs.
    """
    _validate.check_polygon(polygon)
    edge_tuple = _validate.check_edges(edges, polygon)
    friction = _validate.check_mu(mu)
    normal = _validate.check_nonnegative("min_normal", min_normal)
    n = len(edge_tuple)
    size = polygon.size
    lengths = polygon.edge_lengths.tolist()
    try:
        values = [float(v) for v in l]  # type: ignore[union-attr]
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"placement must be a sequence of numbers, got {l!r}") from None
    if len(values) != n:
        raise InvalidInput(f"placement must have {n} coordinates (one per finger), got shape ({len(values)},)")
    tol = LENGTH_RTOL * size
    for i, v in enumerate(values):
        if not math.isfinite(v):
            raise InvalidInput(f"placement coordinates must be finite, got {values}")
        L = lengths[edge_tuple[i]]
        if v < -tol or v > L + tol:
            raise InvalidInput(
                f"placement l[{i}] = {v:g} is outside edge {edge_tuple[i]}, whose positions run from 0 to {L:g}"
            )
        values[i] = 0.0 if v < 0.0 else (L if v > L else v)
    w = ForceSolver._check_wrench(wrench)
    solver = ForceSolver._light(polygon, edge_tuple, friction, normal)
    return solver.solve(values, w, warm_start=False)
