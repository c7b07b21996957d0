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

* it is *finite and monotone*: from a dual-feasible face (below) it adds one violated
  half-plane at a time (dropping one when its multiplier would turn negative), the objective
  rising strictly at each full step, so it cannot cycle -- a plain semismooth Newton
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

Starting face
-------------
Any face whose minimum-norm point has non-negative multipliers is a valid start: the iteration
reaches the same optimum from it (the QP is strictly convex, and the answer is re-solved on the
final face and certified), so the start changes the time, never the answer. In order:

* warm (:meth:`ForceSolver.solve`): the previous call's active set, when it is dual feasible at
  the new placement (and accepted outright when it certifies as it stands: one 3 x 3 solve);
* cold, with 3 or more fingers and the minimum normal force not dominated by the load
  (``m >= 0.5`` in scaled units, the common case of a hand holding a weight): "every finger
  presses with exactly ``m``" (``J = sum_i b_i b_i'``, one 3 x 3 solve), less the fingers whose
  multiplier is negative there, then less any half-plane whose multiplier is negative on the face
  found. This saves most of the iterations from the empty face, which adds the ``N_i >= m``
  half-planes one at a time;
* otherwise the empty face: the equality-only minimum norm point.

The batch solver runs the iteration in lockstep over placements with index sets (each
placement's arithmetic is elementwise, in ``(n, m)`` finger-major arrays, so a placement's
answer does not depend on its neighbours: no cross-talk), from the same starting faces; each
finger's ``A_i P A_i'`` is computed once per face kind and placement, and the 3 x 3 matrix is
updated by the one finger whose face changes at each step. The single-placement solver runs the
same iteration in plain Python floats, which for these tiny problems is several times faster than
any numpy call. :class:`ForceSolver` precomputes everything that does not depend on the
placement.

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
checked independently of how it was found, and accepted when ``gap / |y|_1 > FORCE_RTOL``, or
exceeds ``FORCE_RTOL`` of the minimum normal force's part ``-m sum_i rho_i`` (:func:`decisive_gap`),
and ``max rho_i <= 1e-12 |y|_1``; this is the dual of the package's feasibility LP. A backend's
answer must also press with ``min_normal``: a normal force short of it by rounding
(``NORMAL_SNAP_RTOL``) is raised to it, a larger shortfall refuses the answer
(:func:`raised_to_min_normal`); a minimum normal force a million times below the load would
otherwise hide within ``FORCE_RTOL`` of the load.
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
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .exceptions import InvalidInput, SolverError
from .solvers import note_fallback, polish, qp_residuals, run_qp, solve_lp, with_fallbacks
from .tolerances import (
    ACTIVE_SET_ADD_RTOL,
    ACTIVE_SET_DEPENDENT_RTOL,
    ACTIVE_SET_SINGULAR_RTOL,
    FARKAS_GAP_FLOOR,
    FARKAS_RECESSION_RTOL,
    FORCE_RTOL,
    LENGTH_RTOL,
    MU_MAX,
    NORMAL_SNAP_RTOL,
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
        ``(m,)`` array of status strings (as :attr:`ForceSolution.status`).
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
    status: NDArray[Any]  # of str (numpy's str_ dtype)
    fallback: NDArray[np.bool_]
    iterations: NDArray[np.int64]
    reasons: dict[int, str] = field(default_factory=dict)
    solver: str = "active-set"


# -------------------------------------------------------------------------------- per-finger tables
_Triple = tuple[float, float, float]
_R3 = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
_Pair = tuple[float, float]
#: One finger at one placement, ``(nx, ny, tx, ty, q, alpha)``: its columns of ``A`` are
#: ``a = (nx, ny, alpha)`` (normal force) and ``b = (tx, ty, q)`` (tangential force).
_Row = tuple[float, float, float, float, float, float]
#: A symmetric 3 x 3 matrix by its upper triangle ``(J00, J01, J02, J11, J12, J22)``.
_Six = tuple[float, float, float, float, float, float]
_ZERO6: _Six = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: The per-finger constants ``(nx, ny, tx, ty, p, sg, q)``: ``alpha = p + l sg``.
_Finger = tuple[float, float, float, float, float, float, float]


class _Table(NamedTuple):
    """Per active-pattern data of one finger, indexed by ``code = bit0 + 2 bit1 + 4 bit2``.

    Half-planes (``c_j . x_i >= d_j``): ``c0 = (1, 0), d0 = m``; ``c1 = (mu, -1)/k``,
    ``c2 = (mu, 1)/k``, ``d1 = d2 = 0``, ``k = sqrt(1 + mu^2)``. For each code: the kind of the
    face (0 the whole plane, 1 a line of direction ``e``, 2 a point, -1 an invalid code), its
    offset ``o``, its projector ``p = (pNN, pNT, pTT)`` (NaN when invalid), and ``r`` (3 x 2),
    giving the active multipliers of a vector ``v`` in the span of the active normals
    (``v = sum_j r_j c_j``), also listed as ``act``: per code, ``(j, r_j, c_j)`` of each active
    half-plane. For ``mu = 0`` only ``c0`` is a half-plane (``T = 0`` is built in).
    """

    mu: float
    m: float
    muk: float
    ck: float
    rows: int
    c: _R3
    kind: tuple[int, ...]
    e: tuple[_Pair, ...]
    o: tuple[_Pair, ...]
    p: tuple[tuple[float, float, float], ...]
    r: tuple[_R3, ...]
    act: tuple[tuple[tuple[int, float, float, float, float], ...], ...]


def _table(mu: float, m: float) -> _Table:
    """The :class:`_Table` of friction ``mu`` and scaled minimum normal force ``m``."""
    nan = math.nan
    zero: _Pair = (0.0, 0.0)
    zero3: _R3 = (zero, zero, zero)
    bad3: _R3 = ((nan, nan), (nan, nan), (nan, nan))
    badp = (nan, nan, nan)
    if mu == 0.0:
        c: _R3 = ((1.0, 0.0), (0.0, -1.0), (0.0, 1.0))
        return _Table(
            mu,
            m,
            0.0,
            1.0,
            1,
            c,
            (1, 2) + (-1,) * 6,
            ((1.0, 0.0),) + (zero,) * 7,
            (zero, (m, 0.0)) + (zero,) * 6,
            ((1.0, 0.0, 0.0), (0.0, 0.0, 0.0)) + (badp,) * 6,
            (zero3, ((1.0, 0.0), zero, zero)) + (bad3,) * 6,
            ((), ((0, 1.0, 0.0, 1.0, 0.0),)) + ((),) * 6,
        )
    k = math.sqrt(1.0 + mu * mu)
    muk, ck = mu / k, 1.0 / k
    c0, c1, c2 = (1.0, 0.0), (muk, -ck), (muk, ck)
    e2, e4 = (ck, muk), (ck, -muk)  # directions of the lines mu N = T and mu N = -T
    h, hm = 0.5 * k, 0.5 * k / mu
    # r of the vertices, from v = sum_j r_j c_j solved by hand: (m, mu m) has c0, c1 active,
    # (m, -mu m) c0, c2, and the apex c1, c2.
    return _Table(
        mu,
        m,
        muk,
        ck,
        3,
        (c0, c1, c2),
        (0, 1, 1, 2, 1, 2, 2, -1),
        (zero, (0.0, 1.0), e2, zero, e4, zero, zero, zero),
        (zero, (m, 0.0), zero, (m, mu * m), zero, (m, -mu * m), zero, zero),
        (
            (1.0, 0.0, 1.0),
            (0.0, 0.0, 1.0),
            (ck * ck, ck * muk, muk * muk),
            (0.0, 0.0, 0.0),
            (ck * ck, -ck * muk, muk * muk),
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            badp,
        ),
        (
            zero3,
            (c0, zero, zero),
            (zero, c1, zero),
            ((1.0, mu), (0.0, -k), zero),
            (zero, zero, c2),
            ((1.0, -mu), zero, (0.0, k)),
            (zero, (hm, -h), (hm, h)),
            bad3,
        ),
        (
            (),
            ((0, 1.0, 0.0, 1.0, 0.0),),
            ((1, muk, -ck, muk, -ck),),
            ((0, 1.0, mu, 1.0, 0.0), (1, 0.0, -k, muk, -ck)),
            ((2, muk, ck, muk, ck),),
            ((0, 1.0, -mu, 1.0, 0.0), (2, 0.0, k, muk, ck)),
            ((1, hm, -h, muk, -ck), (2, hm, h, muk, ck)),
            (),
        ),
    )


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


def _check_placement(
    l: object, n: int, lengths: Sequence[float] | None, tol: float, edges: Sequence[int]
) -> list[float]:
    """One placement as ``n`` plain floats, each within ``tol`` of its edge (then clipped onto it)."""
    seq: Any = l.tolist() if isinstance(l, np.ndarray) else l
    try:
        values = [float(v) for v in seq]
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"placement must be a sequence of {n} numbers, got {l!r}") from None
    if len(values) != n:
        raise InvalidInput(f"placement must have {n} coordinates (one per finger), got shape ({len(values)},)")
    for i, v in enumerate(values):
        if not -math.inf < v < math.inf:
            raise InvalidInput(f"placement coordinates must be finite, got {values}")
        if lengths is not None:
            L = lengths[i]
            if v < 0.0:
                if v < -tol:
                    raise InvalidInput(
                        f"placement l[{i}] = {v:g} is outside edge {edges[i]}, whose positions run from 0 to {L:g}"
                    )
                values[i] = 0.0
            elif v > L:
                if v > L + tol:
                    raise InvalidInput(
                        f"placement l[{i}] = {v:g} is outside edge {edges[i]}, whose positions run from 0 to {L:g}"
                    )
                values[i] = L
    return values


def _check_wrench(wrench: object) -> _Triple:
    """The wrench as three finite plain floats."""
    seq: Any = wrench.tolist() if isinstance(wrench, np.ndarray) else wrench
    try:
        wx, wy, wt = (float(v) for v in seq)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"wrench must be three finite numbers (fx, fy, torque), got {wrench!r}") from None
    if not (-math.inf < wx < math.inf and -math.inf < wy < math.inf and -math.inf < wt < math.inf):
        raise InvalidInput(f"wrench must be three finite numbers (fx, fy, torque), got {wrench!r}")
    return wx, wy, wt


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

    n: int
    edges: tuple[int, ...]
    mu: float
    min_normal: float
    size: float
    fallback: bool
    normals: NDArray[np.float64]
    tangents: NDArray[np.float64]
    starts: NDArray[np.float64]
    reference_point: NDArray[np.float64]
    lengths: NDArray[np.float64] | None
    _fingers: tuple[_Finger, ...]
    _tables: dict[float, _Table]
    _lengths_list: tuple[float, ...] | None
    _tol_l: float
    _c: tuple[float, float]
    #: This thread's warm start (``codes``); None for the one-shot solvers of :func:`solve_forces`.
    _local: threading.local | None
    _columns: tuple[NDArray[np.float64], ...]
    _p: NDArray[np.float64]
    _sg: NDArray[np.float64]
    _q: NDArray[np.float64]

    def __init__(
        self, polygon: Any, edges: Sequence[int], mu: float, *, min_normal: float = 1.0, fallback: bool = True
    ) -> None:
        _validate.check_polygon(polygon)
        self._from_contacts(polygon.contacts(edges, mu), min_normal, fallback)

    @classmethod
    def from_contacts(cls, contacts: Any, *, min_normal: float = 1.0, fallback: bool = True) -> ForceSolver:
        """A solver for a contact model (:class:`graspregion.contact.PlanarContacts`)."""
        self = cls.__new__(cls)
        self._from_contacts(contacts, min_normal, fallback)
        return self

    def _from_contacts(self, contacts: Any, min_normal: float, fallback: bool) -> None:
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
        self._tables = {}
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
    def _light(
        cls, polygon: Any, edges: tuple[int, ...], mu: float, min_normal: float, values: Sequence[float]
    ) -> tuple[ForceSolver, list[_Row]]:
        """A solver for one cold solve (inputs already checked), and the rows of placement ``values``.

        Built in plain floats; it has no warm start (``_local`` is None) and no ``lengths``.
        """
        self = cls.__new__(cls)
        cx, cy = polygon.reference_point.tolist()
        size = polygon.size
        normals = polygon.inward_normals.tolist()
        directions = polygon.edge_directions.tolist()
        starts = polygon.edge_starts.tolist()
        fingers: list[_Finger] = []
        rows: list[_Row] = []
        for e, v in zip(edges, values, strict=True):
            nx, ny = normals[e]
            tx, ty = directions[e]
            sx, sy = starts[e]
            dx, dy = sx - cx, sy - cy
            p, sg, q = (dx * ny - dy * nx) / size, (tx * ny - ty * nx) / size, (dx * ty - dy * tx) / size
            fingers.append((nx, ny, tx, ty, p, sg, q))
            rows.append((nx, ny, tx, ty, q, p + v * sg))
        self.n = len(edges)
        self.edges = edges
        self.mu, self.min_normal, self.size = mu, min_normal, size
        self._c = (cx, cy)
        self._fingers = tuple(fingers)
        self._tables = {}
        self._lengths_list = None
        self._tol_l = LENGTH_RTOL * size
        self._local = None
        self.fallback = True
        return self, rows

    # ------------------------------------------------------------------------------ helpers
    def _table(self, m: float) -> _Table:
        # Cached per scaled min_normal on the instance; values are immutable and a race between
        # threads only computes one twice.
        tab = self._tables.get(m)
        if tab is None:
            tab = _table(self.mu, m)
            if len(self._tables) < 64:
                self._tables[m] = tab
        return tab

    def _check_l(self, l: ArrayLike) -> list[float]:
        return _check_placement(l, self.n, self._lengths_list, self._tol_l, self.edges)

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
            Try the previous call's active set first (this thread's): one 3 x 3 solve and a KKT
            check when it still holds, and otherwise the iteration's starting face when it is
            dual feasible. The answer does not depend on it, only the time.

        Returns
        -------
        ForceSolution
        """
        values = self._check_l(l)
        w = _check_wrench(wrench)
        M, b, m = _scale_wrench(w, self._c, self.size, self.min_normal)
        if M == 0.0:
            return ForceSolution(
                True, np.zeros((self.n, 2)), 0.0, dict.fromkeys(RESIDUAL_KEYS, 0.0), STATUS_OPTIMAL, "trivial"
            )
        if not M < math.inf:
            return _refusal(self.n, f"the load's magnitude {M:g} overflows double precision")
        return self._solve_scaled(values, _rows(self._fingers, values), w, M, b, m, warm_start)

    def _solve_scaled(
        self,
        values: list[float],
        rows: list[_Row],
        w: _Triple,
        M: float,
        b: _Triple,
        m: float,
        warm_start: bool,
    ) -> ForceSolution:
        """:meth:`solve` once the inputs are checked and the problem scaled."""
        tab = self._table(m)
        local = self._local
        warm: tuple[int, ...] | None = getattr(local, "codes", None) if warm_start else None
        if warm is not None:
            cert = _certify_scalar(rows, b, m, tab, warm)
            if cert is not None:
                res = cert[2]
                # the warm active set must be optimal exactly as the iteration would find it
                if res[2] <= ACTIVE_SET_ADD_RTOL and res[3] <= ACTIVE_SET_ADD_RTOL and max(res) <= FORCE_RTOL:
                    return self._held(M, m, rows, cert, "warm-start", 0)
        state = _gi_scalar(rows, b, m, tab, warm)
        status, iterations = state[0], state[1]
        if status == 1:
            codes = tuple(state[2])
            cert = _certify_scalar(rows, b, m, tab, codes)
            if cert is not None and max(cert[2]) <= FORCE_RTOL:
                if local is not None:
                    local.codes = codes
                return self._held(
                    M, m, rows, cert, "warm-start" if iterations == 0 and warm is not None else "active-set", iterations
                )
        elif status == 2:
            if local is not None:
                local.codes = None
            sol = _certify_infeasible(self.n, rows, b, m, self.mu, state[2], iterations)
            if sol is not None:
                return sol
        if local is not None:
            local.codes = None
        return self._fallback_one(values, w, M, b, m, iterations)

    def _held(
        self,
        M: float,
        m: float,
        rows: Sequence[_Row],
        cert: tuple[list[float], list[float], _Residuals],
        method: str,
        its: int,
    ) -> ForceSolution:
        """The held answer in the world frame, from a certified face solution in scaled units.

        A normal force left below ``m`` by rounding (the active set adds a constraint violated by
        more than ``ACTIVE_SET_ADD_RTOL``) is raised to ``m``: in units of a load far above
        ``min_normal``, that shortfall could be most of ``min_normal``.
        """
        xN, xT, residuals = cert
        flat: list[float] = []
        total = 0.0
        peak = 0.0
        for (nx, ny, tx, ty, _, _), N_found, T in zip(rows, xN, xT, strict=True):
            N = N_found if N_found >= m else m
            fx = M * (N * nx + T * tx)
            fy = M * (N * ny + T * ty)
            flat.append(fx)
            flat.append(fy)
            total += N * N + T * T
            if not (fx - fx == 0.0 and fy - fy == 0.0):  # inf or NaN
                peak = math.inf
        if not peak < math.inf:
            return _refusal(self.n, f"the forces (about {math.sqrt(total):g} x {M:g}) overflow double precision")
        norm2 = M * M * total  # may overflow to inf while the forces themselves are finite
        forces = np.array(flat).reshape(self.n, 2)
        return ForceSolution(
            True,
            forces,
            norm2,
            {
                "stationarity": residuals[0],
                "equality": residuals[1],
                "cone": residuals[2],
                "dual": residuals[3],
                "complementarity": residuals[4],
            },  # RESIDUAL_KEYS
            STATUS_OPTIMAL,
            method,
            False,
            its,
        )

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
        w = _check_wrench(wrench)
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
        tab = self._table(m)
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
            xN = np.maximum(xN, m)  # rounding's shortfalls, as in _held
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
    def _fallback_one(
        self, values: list[float], w: _Triple, M: float, b: _Triple, m: float, iterations: int
    ) -> ForceSolution:
        """External QP (Clarabel, then DAQP) and LP (HiGHS), re-certified by the fast path's checks."""
        n = self.n
        if not self.fallback:
            return _refusal(
                n,
                "the exact active-set method could not certify an answer (degenerate active set) and fallback=False",
                STATUS_UNCERTIFIED,
            )
        return _fallback_solve(self, values, M, b, m, iterations)


def _scaled_problem(
    rows_in: Sequence[_Row], mu: float, b: _Triple, m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The scaled QP over ``x = (N_1, T_1, ...)``: ``A x = b``, ``C x >= d`` (dense, for backends)."""
    n = len(rows_in)
    k = math.sqrt(1.0 + mu * mu)
    A = np.zeros((3, 2 * n))
    for i, (nx, ny, tx, ty, q, al) in enumerate(rows_in):
        A[:, 2 * i] = (nx, ny, al)
        A[:, 2 * i + 1] = (tx, ty, q)
    rows: list[NDArray[np.float64]] = []
    rhs: list[float] = []
    eq_rows: list[NDArray[np.float64]] = []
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


def _fallback_solve(
    solver: ForceSolver, values: list[float], M: float, b: _Triple, m: float, iterations: int
) -> ForceSolution:
    """Graspregion's QP chain, then its LP chain for a Farkas vector; every answer re-certified here.

    A backend's answer is polished on its active set (:func:`graspregion.solvers.polish`) and its
    KKT residuals checked (:func:`graspregion.solvers.qp_residuals`) within ``FORCE_RTOL``.
    Infeasibility is decided by an LP for the Farkas vector, ``max b.y - m sum rho_i`` s.t.
    ``rho_i >= a_i.y +- mu b_i.y``, ``rho_i <= 0``, ``|y|_inf <= 1``, whose answer is then checked
    by :func:`farkas_check`. The fallback is recorded (:func:`graspregion.fallback_log`) and
    warned about.
    """
    n = solver.n
    rows = _rows(solver._fingers, values)
    A, bb, C, d = _scaled_problem(rows, solver.mu, b, m)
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
        raised = raised_to_min_normal(x[0::2], m, scale)
        if raised is None:
            raise SolverError(
                name, f"uncertified (a normal force {float(x[0::2].min()):.6g} below {m:.6g}, in load units)"
            )
        x[0::2] = raised
        xN, xT = x[0::2], x[1::2]
        forces = np.array(
            [[M * (xN[i] * f[0] + xT[i] * f[2]), M * (xN[i] * f[1] + xT[i] * f[3])] for i, f in enumerate(rows)]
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
    for i, (nx, ny, tx, ty, q, al) in enumerate(rows):
        a = np.array([nx, ny, al])
        t = np.array([tx, ty, q])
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
        sol = _certify_infeasible(n, rows, b, m, mu, (y[0], y[1], y[2]), iterations)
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


def raised_to_min_normal(normals: ArrayLike, min_normal: float, scale: float) -> NDArray[np.float64] | None:
    """Normal forces raised to ``min_normal`` where rounding left them short; None when a shortfall is more.

    A shortfall up to ``NORMAL_SNAP_RTOL * scale`` (``scale``: the largest of the forces, the load
    and ``min_normal``) is rounding, and raising the force by it moves equilibrium by as little.
    A larger one means the answer does not press with ``min_normal``, which ``FORCE_RTOL`` of a
    load a million times larger would not show.
    """
    values = np.asarray(normals, dtype=float)
    if np.any(min_normal - values > NORMAL_SNAP_RTOL * scale):
        return None
    return np.maximum(values, min_normal)


def _refusal(n: int, reason: str, status: str = STATUS_REFUSED) -> ForceSolution:
    """No answer: ``"refused"`` for magnitudes a float cannot hold, ``"uncertified"`` when nothing certified one."""
    return ForceSolution(False, np.full((n, 2), np.nan), math.nan, {}, status, status, False, 0, None, reason)


# ----------------------------------------------------------------------- scalar (plain-float) path
def _rows(fingers: Sequence[_Finger], values: Sequence[float]) -> list[_Row]:
    """The per-finger columns of ``A`` at placement ``values`` (see :data:`_Row`)."""
    return [(nx, ny, tx, ty, q, p + v * sg) for (nx, ny, tx, ty, p, sg, q), v in zip(fingers, values, strict=True)]


def _solve3(
    J00: float, J01: float, J02: float, J11: float, J12: float, J22: float, r0: float, r1: float, r2: float
) -> tuple[float, float, float] | None:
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


def _contrib(row: _Row, kind: int, e: _Pair) -> _Six:
    """``A_i P A_i'`` of one finger on a face of the given kind (0 plane, 1 line along ``e``, 2 point)."""
    nx, ny, tx, ty, q, al = row
    if kind == 0:
        return (
            nx * nx + tx * tx,
            nx * ny + tx * ty,
            nx * al + tx * q,
            ny * ny + ty * ty,
            ny * al + ty * q,
            al * al + q * q,
        )
    if kind == 1:
        eN, eT = e
        u0 = eN * nx + eT * tx
        u1 = eN * ny + eT * ty
        u2 = eN * al + eT * q
        return (u0 * u0, u0 * u1, u0 * u2, u1 * u1, u1 * u2, u2 * u2)
    return _ZERO6


#: A state of the active-set iteration: ``(codes, xN, xT, u, cons)``, the multipliers ``u`` per
#: finger and half-plane and each finger's ``A_i P_i A_i'``.
_State = tuple[list[int], list[float], list[float], list[list[float]], list[_Six]]


def _face_state(rows: Sequence[_Row], b: _Triple, tab: _Table, codes: list[int]) -> _State | None:
    """The exact minimum of ``|x|^2`` on the face ``codes`` with its multipliers; None if singular.

    The face ``x_i in o_i + range(P_i)`` gives ``x_i = o_i + P_i A_i' lam`` with
    ``(sum_i A_i P_i A_i') lam = b - sum_i A_i o_i``; the multipliers of the active half-planes
    are read off ``x_i - A_i' lam = sum_j u_j c_j``.
    """
    kind, E, O, R = tab.kind, tab.e, tab.o, tab.r
    J00 = J01 = J02 = J11 = J12 = J22 = 0.0
    r0, r1, r2 = b
    cons = []
    for row, code in zip(rows, codes, strict=True):
        con = _contrib(row, kind[code], E[code])
        cons.append(con)
        J00 += con[0]
        J01 += con[1]
        J02 += con[2]
        J11 += con[3]
        J12 += con[4]
        J22 += con[5]
        oN, oT = O[code]
        if oN != 0.0 or oT != 0.0:
            r0 -= row[0] * oN + row[2] * oT
            r1 -= row[1] * oN + row[3] * oT
            r2 -= row[5] * oN + row[4] * oT
    lam = _solve3(J00, J01, J02, J11, J12, J22, r0, r1, r2)
    if lam is None:
        return None
    l0, l1, l2 = lam
    xN: list[float] = []
    xT: list[float] = []
    u: list[list[float]] = []
    for (nx, ny, tx, ty, q, al), code in zip(rows, codes, strict=True):
        zN = nx * l0 + ny * l1 + al * l2
        zT = tx * l0 + ty * l1 + q * l2
        k = kind[code]
        if k == 0:
            xN.append(zN)
            xT.append(zT)
            u.append([0.0, 0.0, 0.0])
            continue
        oN, oT = O[code]
        if k == 1:
            eN, eT = E[code]
            s = eN * zN + eT * zT
            N, T = oN + eN * s, oT + eT * s
        else:
            N, T = oN, oT
        xN.append(N)
        xT.append(T)
        vN, vT = N - zN, T - zT
        (a0, b0), (a1, b1), (a2, b2) = R[code]
        u.append([a0 * vN + b0 * vT, a1 * vN + b1 * vT, a2 * vN + b2 * vT])
    return codes, xN, xT, u, cons


#: The KKT residuals ``(stationarity, equality, cone, dual, complementarity)``.
_Residuals = tuple[float, float, float, float, float]


def _certify_scalar(
    rows: Sequence[_Row], b: _Triple, m: float, tab: _Table, codes: Sequence[int]
) -> tuple[list[float], list[float], _Residuals] | None:
    """The exact face solution of ``codes`` and its KKT residuals; None if the face is singular.

    Each residual is relative to ``max(1, max |x|)`` (complementarity to its square), computed from
    the answer alone: the multipliers are read off ``x_i - A_i' lam = sum_j u_j c_j``, and
    stationarity is what that leaves over, so the certificate does not trust the iteration.
    """
    kind, E, O = tab.kind, tab.e, tab.o
    muk, ck = tab.muk, tab.ck
    zero_mu = tab.rows == 1
    J00 = J01 = J02 = J11 = J12 = J22 = 0.0
    b0, b1, b2 = b
    r0, r1, r2 = b
    for (nx, ny, tx, ty, q, al), code in zip(rows, codes, strict=True):
        k = kind[code]
        if k == 0:
            J00 += nx * nx + tx * tx
            J01 += nx * ny + tx * ty
            J02 += nx * al + tx * q
            J11 += ny * ny + ty * ty
            J12 += ny * al + ty * q
            J22 += al * al + q * q
        elif k == 1:
            eN, eT = E[code]
            u0 = eN * nx + eT * tx
            u1 = eN * ny + eT * ty
            u2 = eN * al + eT * q
            J00 += u0 * u0
            J01 += u0 * u1
            J02 += u0 * u2
            J11 += u1 * u1
            J12 += u1 * u2
            J22 += u2 * u2
        oN, oT = O[code]
        if oN != 0.0 or oT != 0.0:
            r0 -= nx * oN + tx * oT
            r1 -= ny * oN + ty * oT
            r2 -= al * oN + q * oT
    lam = _solve3(J00, J01, J02, J11, J12, J22, r0, r1, r2)
    if lam is None:
        return None
    l0, l1, l2 = lam
    xN: list[float] = []
    xT: list[float] = []
    scale = 1.0
    e0, e1, e2 = -b0, -b1, -b2
    stat = comp = 0.0
    low_s = low_u = 0.0  # the least slack and the least multiplier (both should be >= 0)
    act = tab.act
    for (nx, ny, tx, ty, q, al), code in zip(rows, codes, strict=True):
        zN = nx * l0 + ny * l1 + al * l2
        zT = tx * l0 + ty * l1 + q * l2
        k = kind[code]
        if k == 0:
            N, T = zN, zT
        elif k == 1:
            oN, oT = O[code]
            eN, eT = E[code]
            s = eN * zN + eT * zT
            N, T = oN + eN * s, oT + eT * s
        else:
            N, T = O[code]
        xN.append(N)
        xT.append(T)
        if N > scale or -N > scale:
            scale = abs(N)
        if T > scale or -T > scale:
            scale = abs(T)
        e0 += nx * N + tx * T
        e1 += ny * N + ty * T
        e2 += al * N + q * T
        # slacks of the half-planes (c0 = (1, 0), c1 = (mu, -1)/k, c2 = (mu, 1)/k)
        s0 = N - m
        if zero_mu:
            s1 = s2 = 0.0
            if T > -low_s or -T > -low_s:  # T = 0 is a constraint too
                low_s = -abs(T)
        else:
            s1 = muk * N - ck * T
            s2 = muk * N + ck * T
        if s0 < low_s:
            low_s = s0
        if s1 < low_s:
            low_s = s1
        if s2 < low_s:
            low_s = s2
        # stationarity: x_i - A_i' lam - sum_j u_j c_j = 0 with u_j read off x_i - A_i' lam
        sN = vN = N - zN
        sT = vT = 0.0 if zero_mu else T - zT
        for j, pN, pT, cN, cT in act[code]:
            u = pN * vN + pT * vT
            sN -= u * cN
            sT -= u * cT
            if u < low_u:
                low_u = u
            c = u * (s0 if j == 0 else s1 if j == 1 else s2)
            if c > comp or -c > comp:
                comp = abs(c)
        if sN > stat or -sN > stat:
            stat = abs(sN)
        if sT > stat or -sT > stat:
            stat = abs(sT)
    eq = max(abs(e0), abs(e1), abs(e2))
    return xN, xT, (stat / scale, eq / scale, -low_s / scale, -low_u / scale, comp / (scale * scale))


#: The cold start "every finger at its minimum normal force" is tried when the scaled minimum
#: normal force ``m`` is at least this (the load does not dominate it) and there are 3 or more
#: fingers; it saves most of the iterations of the empty start there (see :func:`_gi_scalar`).
_PRESS_START_MIN = 0.5


def _start_state(rows: Sequence[_Row], b: _Triple, tab: _Table, codes: list[int], drop: bool) -> _State | None:
    """A dual-feasible face solution to start the iteration from, or None.

    From the face ``codes``: if a multiplier is negative, either give up (``drop=False``) or drop
    those half-planes and solve again (``drop=True``), until every multiplier is ``>= 0``. A
    singular face gives None.
    """
    for _ in range(3 * len(codes) + 1):
        state = _face_state(rows, b, tab, codes)
        if state is None:
            return None
        u = state[3]
        negative = False
        for i, ui in enumerate(u):
            if ui[0] < 0.0 or ui[1] < 0.0 or ui[2] < 0.0:
                if not drop:
                    return None
                negative = True
                code = codes[i]
                for j in range(3):
                    if ui[j] < 0.0:
                        code &= ~(1 << j)
                codes[i] = code
        if not negative:
            return state
    return None


def _press_codes(rows: Sequence[_Row], b: _Triple, m: float) -> list[int] | None:
    """The face "every finger presses with ``m``", less the fingers whose multiplier is negative there.

    On that face (code 1 everywhere) only the tangential forces are free, so ``J = sum_i b_i b_i'``
    and the multiplier of ``N_i >= m`` is ``m - a_i . lam``: one 3 x 3 solve. None if singular.
    """
    J00 = J01 = J02 = J11 = J12 = J22 = 0.0
    r0, r1, r2 = b
    for nx, ny, tx, ty, q, al in rows:
        J00 += tx * tx
        J01 += tx * ty
        J02 += tx * q
        J11 += ty * ty
        J12 += ty * q
        J22 += q * q
        r0 -= nx * m
        r1 -= ny * m
        r2 -= al * m
    lam = _solve3(J00, J01, J02, J11, J12, J22, r0, r1, r2)
    if lam is None:
        return None
    l0, l1, l2 = lam
    return [0 if m - (nx * l0 + ny * l1 + al * l2) < 0.0 else 1 for nx, ny, _, _, _, al in rows]


#: What :func:`_gi_scalar` returns: ``(1, iterations, codes)`` optimal active set (to be
#: certified), ``(2, iterations, y)`` infeasible with a candidate Farkas vector, ``(3, iterations,
#: None)`` failed.
_GIResult = tuple[int, int, Any]


def _gi_scalar(rows: Sequence[_Row], b: _Triple, m: float, tab: _Table, warm: Sequence[int] | None = None) -> _GIResult:
    """The Goldfarb-Idnani dual active-set method in plain floats.

    It starts from a dual-feasible face: the warm-start codes when they are one; else, with 3 or
    more fingers and ``m >= _PRESS_START_MIN``, the face "every finger presses with exactly ``m``"
    with its negative multipliers dropped; else the empty face (the equality-only minimum norm
    point). Any dual-feasible face is a valid start: the iteration then adds violated half-planes
    one at a time and reaches the same optimum, so the start changes the time, not the answer.
    Half-planes are scanned in the same (row-major) order as the vectorised path.
    """
    n = len(rows)
    kind, E, C = tab.kind, tab.e, tab.c
    muk, ck = tab.muk, tab.ck
    three = tab.rows == 3
    start = None
    if warm is not None:
        start = _start_state(rows, b, tab, list(warm), False)
    if start is None and three and n >= 3 and m >= _PRESS_START_MIN:
        press = _press_codes(rows, b, m)
        if press is not None:
            start = _start_state(rows, b, tab, press, True)
    if start is None:
        start = _face_state(rows, b, tab, [0] * n)
        if start is None:
            return 3, 0, None
    codes, xN, xT, u, cons = start
    act = tab.act
    idx = range(n)
    J00 = J01 = J02 = J11 = J12 = J22 = 0.0
    dirty = True
    pk = -1
    pj = 0
    for it in range(1, _MAX_ITER + 1):
        if pk < 0:
            # the most violated half-plane, ties to the first in row-major (j * n + i) order; a
            # violation must exceed ACTIVE_SET_ADD_RTOL * max(1, max |x|), tested after the scan
            worst = -ACTIVE_SET_ADD_RTOL
            best = -1
            for i, N, T, code in zip(idx, xN, xT, codes, strict=True):
                if not code & 1:
                    s = N - m
                    if s < worst or s == worst and i < best:
                        worst, best = s, i
                if three:
                    a = muk * N
                    c = ck * T
                    if not code & 2:
                        s = a - c
                        if s < worst or s == worst and n + i < best:
                            worst, best = s, n + i
                    if not code & 4:
                        s = a + c
                        if s < worst or s == worst and 2 * n + i < best:
                            worst, best = s, 2 * n + i
            if best >= 0 and worst >= -ACTIVE_SET_ADD_RTOL * max(1.0, max(xN), -min(xN), max(xT), -min(xT)):
                best = -1
            if best < 0:
                return 1, it - 1, codes
            pj, pk = divmod(best, n)
        if dirty:
            J00 = J01 = J02 = J11 = J12 = J22 = 0.0
            for con in cons:
                J00 += con[0]
                J01 += con[1]
                J02 += con[2]
                J11 += con[3]
                J12 += con[4]
                J22 += con[5]
            dirty = False
        # the step: theta = J^-1 A_k P_k c_p, w = c_p - A' theta, z = P w (primal), r (dual)
        cN, cT = C[pj]
        code = codes[pk]
        kp = kind[code]
        if kp == 0:
            qN, qT = cN, cT
        elif kp == 1:
            eN, eT = E[code]
            s = eN * cN + eT * cT
            qN, qT = eN * s, eT * s
        else:
            qN = qT = 0.0
        fx, fy, gx, gy, gq, fa = rows[pk]
        th = _solve3(J00, J01, J02, J11, J12, J22, fx * qN + gx * qT, fy * qN + gy * qT, fa * qN + gq * qT)
        if th is None:
            return 3, it, None
        t0, t1_, t2_ = th
        zN: list[float] = []
        zT: list[float] = []
        rr: list[list[tuple[int, float]]] = []
        zz = 0.0
        t1 = math.inf
        bi = bj = -1
        for i, (nx, ny, tx, ty, q, al), code in zip(idx, rows, codes, strict=True):
            wN = -(nx * t0 + ny * t1_ + al * t2_)
            wT = -(tx * t0 + ty * t1_ + q * t2_)
            if i == pk:
                wN += cN
                wT += cT
            k = kind[code]
            if k == 0:
                zN.append(wN)
                zT.append(wT)
                zz += wN * wN + wT * wT
                rr.append([])
                continue
            if k == 1:
                eN, eT = E[code]
                s = eN * wN + eT * wT
                a, c = eN * s, eT * s
                zN.append(a)
                zT.append(c)
                zz += a * a + c * c
                vN, vT = wN - a, wT - c
            else:
                zN.append(0.0)
                zT.append(0.0)
                vN, vT = wN, wT
            ri = []
            ui = u[i]
            for j, pN, pT, _, _ in act[code]:
                r = pN * vN + pT * vT
                ri.append((j, r))
                if r > 0.0:
                    ratio = ui[j] / r
                    if ratio < t1 or ratio == t1 and j * n + i < bj * n + bi:
                        t1, bi, bj = ratio, i, j
            rr.append(ri)
        dependent = zz <= ACTIVE_SET_DEPENDENT_RTOL
        t2 = math.inf
        if dependent:
            if bi < 0:
                # Farkas: c_p = sum r_j c_j + A' theta with r_j <= 0 -> y = -theta.
                return 2, it, (-t0, -t1_, -t2_)
            t = t1
        else:
            sp = cN * xN[pk] + cT * xT[pk] - (m if pj == 0 else 0.0)
            t2 = -sp / zz
            t = t2 if t2 <= t1 else t1
            xN = [a + t * c for a, c in zip(xN, zN, strict=True)]
            xT = [a + t * c for a, c in zip(xT, zT, strict=True)]
        for ui, ri in zip(u, rr, strict=True):
            for j, r in ri:
                ui[j] -= t * r
        u[pk][pj] += t
        if not dependent and t == t2:
            code = codes[pk] | 1 << pj
            codes[pk] = code
            cons[pk] = _contrib(rows[pk], kind[code], E[code])
            pk = -1
        else:
            code = codes[bi] & ~(1 << bj)
            codes[bi] = code
            u[bi][bj] = 0.0
            cons[bi] = _contrib(rows[bi], kind[code], E[code])
        dirty = True
    return 3, _MAX_ITER, None


def farkas_check(rows: Sequence[_Row], b: _Triple, m: float, mu: float, y: _Triple) -> tuple[float, float]:
    """``(gap / |y|_1, max rho_i / |y|_1)`` for a candidate Farkas vector ``y`` (see the module docstring)."""
    y0, y1, y2 = y
    norm = abs(y0) + abs(y1) + abs(y2)
    if not norm > 0.0 or not math.isfinite(norm):
        return -math.inf, math.inf
    y0, y1, y2 = y0 / norm, y1 / norm, y2 / norm
    total = 0.0
    worst = -math.inf
    for nx, ny, tx, ty, q, al in rows:
        rho = nx * y0 + ny * y1 + al * y2 + mu * abs(tx * y0 + ty * y1 + q * y2)
        total += rho
        if rho > worst:
            worst = rho
    gap = b[0] * y0 + b[1] * y1 + b[2] * y2 - m * total
    return gap, worst


def decisive_gap(gap: Any, pressing: Any) -> Any:
    """Whether a Farkas gap proves "not held" (elementwise for arrays).

    ``gap = y . b - m sum_i rho_i`` (scaled, ``|y|_1 = 1``) bounds how far every force system with
    normal forces ``>= m`` misses equilibrium; ``pressing = -m sum_i rho_i >= 0`` is the part the
    minimum normal force contributes. Decisive when the miss exceeds ``FORCE_RTOL`` of the load, or
    when ``m`` would have to be relaxed by more than ``FORCE_RTOL`` of itself for a force system to
    balance (``gap > FORCE_RTOL * pressing``), above rounding (``FARKAS_GAP_FLOOR``): a minimum
    normal force far below the load then still decides, as in :func:`raised_to_min_normal`.
    """
    return (gap > FORCE_RTOL) | ((gap > FARKAS_GAP_FLOOR) & (gap > FORCE_RTOL * pressing))


def _certify_infeasible(
    n: int, rows: Sequence[_Row], b: _Triple, m: float, mu: float, y: _Triple, iterations: int
) -> ForceSolution | None:
    """A not-held answer when ``y`` is a Farkas certificate (checked here), else None."""
    gap, recession = farkas_check(rows, b, m, mu, y)
    y0, y1, y2 = y
    norm = abs(y0) + abs(y1) + abs(y2)
    load_part = (b[0] * y0 + b[1] * y1 + b[2] * y2) / norm if norm > 0 else 0.0
    if decisive_gap(gap, gap - load_part) and recession <= FARKAS_RECESSION_RTOL:
        norm = abs(y[0]) + abs(y[1]) + abs(y[2])
        return ForceSolution(
            False,
            np.full((n, 2), np.nan),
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
_F64 = NDArray[np.float64]
_I64 = NDArray[np.int64]
_Bool = NDArray[np.bool_]
_Arrays3 = tuple[_F64, _F64, _F64]
_Arrays6 = tuple[_F64, _F64, _F64, _F64, _F64, _F64]


def _solve3v(J: Sequence[_F64] | _F64, r: Sequence[_F64]) -> tuple[_Arrays3, _Bool]:
    """:func:`_solve3` elementwise: the solutions and where the system is (relatively) singular."""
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
    """Per-placement data of a block, finger-major: constants ``(n, 1)``, ``al`` ``(n, k)``."""

    __slots__ = ("nx", "ny", "tx", "ty", "q", "al")

    def __init__(self, columns: tuple[_F64, ...], al: _F64) -> None:
        self.nx, self.ny, self.tx, self.ty, self.q = columns
        self.al = al

    def sub(self, cols: _I64) -> _Geo:
        """The same fingers at the placements ``cols`` only."""
        return _Geo((self.nx, self.ny, self.tx, self.ty, self.q), self.al[:, cols])


class _Blocks:
    """``A_i P A_i'`` of every finger, face and placement of a block, gathered by index.

    Stored once per block as ``(6, S, n, count)`` (flattened), one slot per kind of face with a
    nonzero projector (the plane and the lines) and one zero slot shared by the points, so the
    3 x 3 matrix of any active set at any placement is a gather and a sum over fingers (in finger
    order, the same for a placement whatever its neighbours).
    """

    __slots__ = ("flat", "slot", "stride", "count", "fin")

    def __init__(self, g: _Geo, tab: _Table) -> None:
        n, count = g.al.shape
        live = [code for code in range(8) if tab.kind[code] in (0, 1)]
        slot = np.full(8, len(live), dtype=np.int64)
        out = np.empty((6, len(live) + 1, n, count))
        out[:, len(live)] = 0.0
        nx, ny, tx, ty, q, al = g.nx, g.ny, g.tx, g.ty, g.q, g.al
        for s, code in enumerate(live):
            slot[code] = s
            # The scalar path's formulas, on arrays: the same floating-point operations.
            terms = _contrib((nx, ny, tx, ty, q, al), tab.kind[code], tab.e[code])  # type: ignore[arg-type]
            for e, term in enumerate(terms):
                out[e, s] = term
        self.flat = out.reshape(6, -1)
        self.slot = slot
        self.stride = n * count
        self.count = count
        self.fin = np.arange(n)[:, None] * count

    def jacobian(self, codes: _I64, cols: _I64) -> _F64:
        """``sum_i A_i P_i A_i'`` ``(6, k)`` of faces ``codes`` ``(n, k)`` at block columns ``cols``."""
        index = self.slot[codes] * self.stride + self.fin + cols
        return self.flat.take(index, axis=1).sum(axis=1)

    def finger(self, fingers: _I64, codes: _I64, cols: _I64) -> _F64:
        """``A_i P A_i'`` ``(6, k)`` of one finger per column."""
        return self.flat.take(self.slot[codes] * self.stride + fingers * self.count + cols, axis=1)


def _tab_arrays(tab: _Table) -> dict[str, _F64]:
    P, O, R = tab.p, tab.o, tab.r
    arr = {
        "PNN": np.array([p[0] for p in P]),
        "PNT": np.array([p[1] for p in P]),
        "PTT": np.array([p[2] for p in P]),
        "ON": np.array([o[0] for o in O]),
        "OT": np.array([o[1] for o in O]),
    }
    # (3, 8): row j of R of each code, zero for the invalid codes (never used)
    arr["RN"] = np.nan_to_num(np.array([[r[j][0] for r in R] for j in range(3)]))
    arr["RT"] = np.nan_to_num(np.array([[r[j][1] for r in R] for j in range(3)]))
    return arr


def _face_v(g: _Geo, b: _Triple, tab_arr: dict[str, _F64], codes: _I64, J: _F64) -> tuple[_Arrays3, _F64, _F64, _Bool]:
    """Vectorised face solution (as :func:`_face_state`): ``(lam, xN, xT, singular)``."""
    pNN, pNT, pTT = tab_arr["PNN"][codes], tab_arr["PNT"][codes], tab_arr["PTT"][codes]
    oN, oT = tab_arr["ON"][codes], tab_arr["OT"][codes]
    k = codes.shape[1]
    r0 = np.full(k, b[0])
    r1 = np.full(k, b[1])
    r2 = np.full(k, b[2])
    for i in range(codes.shape[0]):
        r0 -= g.nx[i] * oN[i] + g.tx[i] * oT[i]
        r1 -= g.ny[i] * oN[i] + g.ty[i] * oT[i]
        r2 -= g.al[i] * oN[i] + g.q[i] * oT[i]
    (l0, l1, l2), singular = _solve3v(J, (r0, r1, r2))
    zN = g.nx * l0 + g.ny * l1 + g.al * l2
    zT = g.tx * l0 + g.ty * l1 + g.q * l2
    xN = oN + pNN * zN + pNT * zT
    xT = oT + pNT * zN + pTT * zT
    return (l0, l1, l2), xN, xT, singular


def _multipliers_v(g: _Geo, lam: _Arrays3, xN: _F64, xT: _F64, codes: _I64, RN: _F64, RT: _F64) -> _F64:
    """The multipliers ``(3, n, k)`` of a face solution: ``x_i - A_i' lam = sum_j u_j c_j``."""
    l0, l1, l2 = lam
    vN = xN - (g.nx * l0 + g.ny * l1 + g.al * l2)
    vT = xT - (g.tx * l0 + g.ty * l1 + g.q * l2)
    return RN.take(codes, axis=1) * vN + RT.take(codes, axis=1) * vT


def _start_v(
    g: _Geo, blocks: _Blocks, b: _Triple, m: float, tab: _Table, tab_arr: dict[str, _F64]
) -> tuple[_I64, _F64, _F64, _F64, _Bool]:
    """Vectorised starting faces of :func:`_gi_scalar` (cold): ``(codes, xN, xT, u, singular)``.

    With 3 or more fingers and ``m >= _PRESS_START_MIN``: "every finger presses with ``m``", less
    the fingers whose multiplier is negative there, then less any half-plane whose multiplier is
    negative on the face found, until every multiplier is ``>= 0``; placements where that fails
    (or a face is singular) start from the empty face.
    """
    n, count = g.al.shape
    RN, RT = tab_arr["RN"], tab_arr["RT"]
    codes = np.zeros((n, count), dtype=np.int64)
    every = np.arange(count)
    xN_s = np.empty((n, count))
    xT_s = np.empty((n, count))
    u_s = np.empty((3, n, count))
    found = np.zeros(count, dtype=bool)
    if tab.rows == 3 and n >= 3 and m >= _PRESS_START_MIN:
        # J = sum_i b_i b_i' is the same at every placement; only r2 = b2 - m sum_i alpha_i varies
        tx, ty, q = g.tx[:, 0], g.ty[:, 0], g.q[:, 0]
        Jp = [np.full(count, float(v)) for v in (tx @ tx, tx @ ty, tx @ q, ty @ ty, ty @ q, q @ q)]
        r0 = np.full(count, b[0] - m * float(g.nx[:, 0].sum()))
        r1 = np.full(count, b[1] - m * float(g.ny[:, 0].sum()))
        r2 = b[2] - m * g.al.sum(axis=0)
        (l0, l1, l2), sing = _solve3v(Jp, (r0, r1, r2))
        press = m - (g.nx * l0 + g.ny * l1 + g.al * l2) >= 0.0
        codes = np.where(press & ~sing, 1, 0).astype(np.int64)
        todo = every[~sing]
        weights = np.array([1, 2, 4])[:, None, None]
        for _ in range(3 * n + 1):
            if not len(todo):
                break
            sub = g.sub(todo)
            sub_codes = codes[:, todo]
            lam, xN, xT, sing = _face_v(sub, b, tab_arr, sub_codes, blocks.jacobian(sub_codes, todo))
            u = _multipliers_v(sub, lam, xN, xT, sub_codes, RN, RT)
            negative = u < 0.0
            drop = negative.any(axis=(0, 1)) & ~sing
            codes[:, todo[sing]] = 0
            good = ~drop & ~sing
            if good.any():
                at = todo[good]
                xN_s[:, at], xT_s[:, at], u_s[:, :, at] = xN[:, good], xT[:, good], u[:, :, good]
                found[at] = True
            if drop.any():
                codes[:, todo[drop]] &= ~(negative[:, :, drop] * weights).sum(axis=0)
            todo = todo[drop]
        codes[:, todo] = 0  # still not dual feasible: the empty start
    singular = np.zeros(count, dtype=bool)
    rest = every[~found]
    if len(rest):
        sub = g.sub(rest)
        sub_codes = codes[:, rest]
        lam, xN, xT, sing = _face_v(sub, b, tab_arr, sub_codes, blocks.jacobian(sub_codes, rest))
        xN_s[:, rest], xT_s[:, rest] = xN, xT
        u_s[:, :, rest] = _multipliers_v(sub, lam, xN, xT, sub_codes, RN, RT)
        singular[rest] = sing
    np.maximum(u_s, 0.0, out=u_s)  # dual feasible by construction; rounding aside
    return codes, xN_s, xT_s, u_s, singular


def _kkt_v(
    g: _Geo, b: _Triple, m: float, tab: _Table, tab_arr: dict[str, _F64], codes: _I64, lam: _Arrays3, xN: _F64, xT: _F64
) -> tuple[tuple[_F64, ...], _Bool]:
    """Vectorised :func:`_certify_scalar` residuals and the acceptance mask."""
    mu_k, ck = tab.muk, tab.ck
    zero_mu = tab.rows == 1
    l0, l1, l2 = lam
    scale = np.maximum(1.0, np.maximum(abs(xN).max(axis=0), abs(xT).max(axis=0)))
    e0 = (g.nx * xN + g.tx * xT).sum(axis=0) - b[0]
    e1 = (g.ny * xN + g.ty * xT).sum(axis=0) - b[1]
    e2 = (g.al * xN + g.q * xT).sum(axis=0) - b[2]
    zN = g.nx * l0 + g.ny * l1 + g.al * l2
    zT = g.tx * l0 + g.ty * l1 + g.q * l2
    vN, vT = xN - zN, xT - zT
    u = tab_arr["RN"].take(codes, axis=1) * vN + tab_arr["RT"].take(codes, axis=1) * vT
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
    dual = np.maximum(-u.min(axis=0), 0.0).max(axis=0)
    comp = np.maximum(np.maximum(abs(u[0] * s0), abs(u[1] * s1)), abs(u[2] * s2)).max(axis=0)
    eq = np.maximum(np.maximum(abs(e0), abs(e1)), abs(e2))
    res = (stat / scale, eq / scale, cone / scale, dual / scale, comp / (scale * scale))
    ok = np.ones(len(scale), dtype=bool)
    for r in res:
        ok &= r <= FORCE_RTOL
    return res, ok


#: What :func:`_solve_arrays` returns: ``(status, xN, xT, kkt, y, farkas_gap, iterations)``.
_BatchResult = tuple[_I64, _F64, _F64, list[_F64], _F64, _F64, _I64]


def _solve_arrays(solver: ForceSolver, alpha: _F64, b: _Triple, m: float, tab: _Table) -> _BatchResult:
    """Goldfarb-Idnani in lockstep over the columns of ``alpha`` ``(n, count)``.

    State arrays are finger-major ``(n, k)`` (or ``(3, n, k)`` per half-plane) over the ``k``
    placements still running; finished placements leave the working set, and every operation is
    elementwise per placement, so each placement's arithmetic is exactly what it would be alone.
    The iteration's 3 x 3 matrix is updated by the one finger whose face changed.

    Returns ``(status, xN, xT, kkt, y, farkas_gap, iterations)`` with status 1 optimal
    (certified), 2 infeasible (certified), 3 needs the fallback.
    """
    n, count = alpha.shape
    tab_arr = _tab_arrays(tab)
    c = tab.c
    zero_mu = tab.rows == 1
    rowN = np.array([c[0][0], c[1][0], c[2][0]])
    rowT = np.array([c[0][1], c[1][1], c[2][1]])
    rowN3, rowT3 = rowN[:, None, None], rowT[:, None, None]
    rowd = np.array([m, 0.0, 0.0])
    rowd3 = rowd[:, None, None]
    PNN, PNT, PTT = tab_arr["PNN"], tab_arr["PNT"], tab_arr["PTT"]
    RN, RT = tab_arr["RN"], tab_arr["RT"]
    bits = np.array([1, 2, 4])[:, None, None]
    invalid = np.array([False, zero_mu, zero_mu])[:, None, None]
    status = np.zeros(count, dtype=np.int64)
    iterations = np.zeros(count, dtype=np.int64)
    y_all = np.full((3, count), np.nan)
    gap_all = np.full(count, np.nan)

    g = _Geo(solver._columns, alpha)
    nx, ny, tx, ty, q = g.nx, g.ny, g.tx, g.ty, g.q
    blocks = _Blocks(g, tab)
    codes_all, xN, xT, u, singular = _start_v(g, blocks, b, m, tab, tab_arr)
    status[singular] = 3
    run = np.flatnonzero(~singular)
    xN, xT = xN[:, run], xT[:, run]
    codes = codes_all[:, run]
    u = u[:, :, run]
    J = blocks.jacobian(codes, run)
    pk = np.full(len(run), -1)
    pj = np.zeros(len(run), dtype=np.int64)
    al = alpha[:, run]

    def keep_only(keep: _Bool) -> None:
        nonlocal run, xN, xT, codes, u, pk, pj, al, J
        run, xN, xT, codes, u = run[keep], xN[:, keep], xT[:, keep], codes[:, keep], u[:, :, keep]
        pk, pj, al, J = pk[keep], pj[keep], al[:, keep], J[:, keep]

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
                keep_only(~done)
                k = len(run)
                if not k:
                    break
        cols = np.arange(k)
        pNN, pNT, pTT = PNN[codes], PNT[codes], PTT[codes]
        cN, cT = rowN[pj], rowT[pj]
        kNN, kNT, kTT = pNN[pk, cols], pNT[pk, cols], pTT[pk, cols]
        qN = kNN * cN + kNT * cT
        qT = kNT * cN + kTT * cT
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
        r = RN.take(codes, axis=1) * vN + RT.take(codes, axis=1) * vT  # (3, n, k), zero on inactive rows
        pos = r > 0.0
        ratio = np.where(pos, u / np.where(pos, r, 1.0), np.inf).reshape(3 * n, k)
        bidx = ratio.argmin(axis=0)
        t1 = ratio[bidx, cols]
        dependent = zz <= ACTIVE_SET_DEPENDENT_RTOL
        infeasible = dependent & ~(t1 < np.inf)
        sp = cN * xN[pk, cols] + cT * xT[pk, cols] - rowd[pj]
        t2 = np.where(dependent, np.inf, -sp / np.where(dependent, 1.0, zz))
        full = ~dependent & (t2 <= t1)
        t = np.where(full, t2, np.where(infeasible, 0.0, t1))
        tm = np.where(dependent, 0.0, t)
        xN = xN + tm * zN
        xT = xT + tm * zT
        u -= t * r
        u[pj, pk, cols] += t
        # add p (full step) or drop the blocking half-plane (partial step); update J by that finger
        drop = ~full & ~infeasible & ~sing
        change = full & ~sing | drop
        fi = np.where(full, pk, bidx % n)
        fj = np.where(full, pj, bidx // n)
        old = codes[fi, cols]
        new = np.where(full, old | 1 << fj, old & ~(1 << fj))
        ci = cols[change]
        codes[fi[change], ci] = new[change]
        u[fj[drop], fi[drop], cols[drop]] = 0.0
        J[:, ci] += blocks.finger(fi[change], new[change], run[ci]) - blocks.finger(fi[change], old[change], run[ci])
        pk = np.where(full, -1, pk)
        stop = infeasible | sing
        if stop.any():
            sel = infeasible & ~sing
            where = run[sel]
            y_all[:, where] = -np.array([t0[sel], t1_[sel], t2_[sel]])
            status[where] = 2
            status[run[sing]] = 3
            iterations[run[stop]] = it
            keep_only(~stop)
    if len(run):
        status[run] = 3
        iterations[run] = _MAX_ITER

    # ---- certify: exact face solve and KKT residuals for the optimal ones
    kkt = [np.full(count, np.nan) for _ in RESIDUAL_KEYS]
    xN_all = np.full((n, count), np.nan)
    xT_all = np.full((n, count), np.nan)
    opt = np.flatnonzero(status == 1)
    if len(opt):
        go = g.sub(opt)
        co = codes_all[:, opt]
        lam, xNo, xTo, sing = _face_v(go, b, tab_arr, co, blocks.jacobian(co, opt))
        res, ok = _kkt_v(go, b, m, tab, tab_arr, co, lam, xNo, xTo)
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
        gap = b[0] * y[0] + b[1] * y[1] + b[2] * y[2] - m * rho.sum(axis=0)
        pressing = -m * rho.sum(axis=0)
        good = decisive_gap(gap, pressing) & (rho.max(axis=0) <= FARKAS_RECESSION_RTOL) & np.isfinite(norm)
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
    count = polygon.num_edges
    # The package's checks (same exceptions, same messages), skipped when plain Python values
    # pass them trivially: a tuple of distinct in-range ints, finite non-negative floats.
    if (
        type(edges) is tuple
        and len(edges) >= 2
        and all(type(e) is int and 0 <= e < count for e in edges)
        and len(set(edges)) == len(edges)
    ):
        edge_tuple: tuple[int, ...] = edges
    else:
        edge_tuple = _validate.check_edges(edges, polygon)
    friction = mu if type(mu) is float and 0.0 <= mu <= MU_MAX else _validate.check_mu(mu)
    if type(min_normal) is float and 0.0 <= min_normal < math.inf:
        normal = min_normal
    else:
        normal = _validate.check_nonnegative("min_normal", min_normal)
    lengths = polygon.edge_lengths.tolist()
    size = polygon.size
    values = _check_placement(l, len(edge_tuple), [lengths[e] for e in edge_tuple], LENGTH_RTOL * size, edge_tuple)
    w = _check_wrench(wrench)
    solver, rows = ForceSolver._light(polygon, edge_tuple, friction, normal, values)
    M, b, m = _scale_wrench(w, solver._c, size, normal)
    if M == 0.0:
        return ForceSolution(
            True, np.zeros((solver.n, 2)), 0.0, dict.fromkeys(RESIDUAL_KEYS, 0.0), STATUS_OPTIMAL, "trivial"
        )
    if not M < math.inf:
        return _refusal(solver.n, f"the load's magnitude {M:g} overflows double precision")
    return solver._solve_scaled(values, rows, w, M, b, m, False)
