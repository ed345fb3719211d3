"""Relative pose between two calibrated views (the paper's off-line ``c0_T_cd`` step).

Views ``a`` (initial, ``c0``) and ``b`` (desired, ``cd``) see the same ``N`` points; the pose
``a_T_b = (R, t)`` maps ``p_a = R p_b + t``. In normalized homogeneous coordinates
``m = [x, y, 1]``:

* **Essential matrix**: ``m_a^T E m_b = 0`` with ``E = [t]x R``. Initial estimate by OpenCV's
  5-point solver in least-median-of-squares mode (``findEssentialMat(method=LMEDS)``, whose
  sampler is seeded with a fixed state, so the result is deterministic) and, for ``N >= 8``, the
  normalized linear 8-point algorithm with rank-2 projection; each is refined by minimising the
  Sampson error over ``(R, t in S^2)`` (Levenberg-Marquardt). ``E`` decomposes into four
  ``(R, t)`` (``E = U diag(1,1,0) V^T``, ``R = U W V^T`` or ``U W^T V^T``, ``t = +-u3``); the one
  that puts the points in front of both cameras (cheirality) is kept.
* **Homography** (coplanar points, ``n^T p_b = d``): ``m_a ~ H m_b`` with ``H = R + t n^T / d``,
  decomposed by ``decomposeHomographyMat`` into up to four solutions; visibility (all points in
  front, ``filterHomographyDecompByVisibleRefpoints``) leaves two, and the plane normal decides:
  the solution whose ``n`` is closest to the optical axis of ``b`` (a target facing the camera),
  after the Sampson error of all points (which separates them when some points are off-plane).
* **Pure rotation**: ``m_a ~ R m_b`` (no parallax); ``t = 0``, the structure is unobservable.

**Scale.** Two views give ``t`` up to scale. It is fixed by one scalar prior ``Z*``: the mean
depth of the points in view ``b`` (the target's approximate distance at the desired pose), i.e.
``t = s t_unit`` with ``s = Z* / mean_k Z_b,k(t_unit)``. A relative error of the prior scales
``t`` and the structure by the same factor; the rotation is unaffected.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from hybridvs.geometry import exp3, log3, make_pose, skew
from hybridvs.modelfree.degeneracy import (
    DegenerateGeometryError,
    homography_fit,
    planarity,
    rotation_fit,
)
from hybridvs.modelfree.triangulate import homogeneous, triangulate_midpoint

FloatArray = NDArray[np.float64]

#: Fewest correspondences for the essential matrix (the 5-point solver needs 5; one more
#: removes its multiple solutions in general position).
MIN_POINTS_ESSENTIAL = 6
#: Fewest correspondences for a homography.
MIN_POINTS_HOMOGRAPHY = 4

Model = Literal["essential", "homography", "rotation"]


def essential_from_pose(R: ArrayLike, t: ArrayLike) -> FloatArray:
    """``E = [t]x R`` so that ``m_a^T E m_b = 0`` for ``p_a = R p_b + t``."""
    return skew(np.asarray(t, dtype=float)) @ np.asarray(R, dtype=float)


def sampson_distance(E: ArrayLike, xy_a: ArrayLike, xy_b: ArrayLike) -> FloatArray:
    """Signed Sampson distance of each correspondence to the epipolar constraint.

    ``d = m_a^T E m_b / sqrt((E m_b)_1^2 + (E m_b)_2^2 + (E^T m_a)_1^2 + (E^T m_a)_2^2)``, the
    first-order geometric distance (normalized units) with isotropic noise in both images.

    Returns:
        ``(N,)`` distances.
    """
    E = np.asarray(E, dtype=float)
    ma = homogeneous(xy_a)
    mb = homogeneous(xy_b)
    Emb = mb @ E.T
    Etma = ma @ E
    num = np.sum(ma * Emb, axis=-1)
    den = np.sqrt(Emb[:, 0] ** 2 + Emb[:, 1] ** 2 + Etma[:, 0] ** 2 + Etma[:, 1] ** 2)
    return num / np.maximum(den, 1e-300)


def _hartley(xy: FloatArray) -> FloatArray:
    """Similarity ``T`` moving the centroid to 0 and the mean distance to sqrt(2)."""
    c = xy.mean(axis=0)
    d = np.mean(np.linalg.norm(xy - c, axis=-1))
    s = np.sqrt(2.0) / max(d, 1e-12)
    return np.array([[s, 0.0, -s * c[0]], [0.0, s, -s * c[1]], [0.0, 0.0, 1.0]])


def essential_linear(xy_a: ArrayLike, xy_b: ArrayLike) -> FloatArray:
    """Normalized 8-point estimate of ``E`` projected onto the essential manifold.

    Solves ``A vec(E) = 0`` (rows ``kron(m_a, m_b)``) in Hartley-normalized coordinates by SVD,
    then replaces the singular values by ``(1, 1, 0)``.

    Raises:
        DegenerateGeometryError: ``too_few_points`` for ``N < 8``.
    """
    a = np.asarray(xy_a, dtype=float)
    b = np.asarray(xy_b, dtype=float)
    if len(a) < 8:
        raise DegenerateGeometryError("too_few_points", f"8-point needs 8, got {len(a)}", len(a))
    Ta, Tb = _hartley(a), _hartley(b)
    ma = homogeneous(a) @ Ta.T
    mb = homogeneous(b) @ Tb.T
    A = np.einsum("ni,nj->nij", ma, mb).reshape(len(a), 9)
    F = np.linalg.svd(A)[2][-1].reshape(3, 3)
    E = Ta.T @ F @ Tb
    U, _, Vt = np.linalg.svd(E)
    return U @ np.diag([1.0, 1.0, 0.0]) @ Vt


def decompose_essential(E: ArrayLike) -> list[tuple[FloatArray, FloatArray]]:
    """The four ``(R, t_unit)`` with ``E ~ [t]x R``.

    ``E = U diag(1, 1, 0) V^T`` (``U``, ``V`` made proper rotations), ``W = Rz(pi/2)``:
    ``R in {U W V^T, U W^T V^T}``, ``t = +-u3``.
    """
    U, _, Vt = np.linalg.svd(np.asarray(E, dtype=float))
    if np.linalg.det(U) < 0:
        U = -U
    if np.linalg.det(Vt) < 0:
        Vt = -Vt
    W = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    t = U[:, 2]
    return [(U @ W @ Vt, t), (U @ W @ Vt, -t), (U @ W.T @ Vt, t), (U @ W.T @ Vt, -t)]


def select_by_cheirality(
    candidates: list[tuple[FloatArray, FloatArray]], xy_a: ArrayLike, xy_b: ArrayLike
) -> tuple[FloatArray, FloatArray, int]:
    """The candidate putting the most points in front of both cameras.

    Returns:
        ``(R, t, n_front)``.
    """
    best = None
    for R, t in candidates:
        n = int(np.sum(triangulate_midpoint(make_pose(R, t), xy_a, xy_b).in_front))
        if best is None or n > best[2]:
            best = (R, t, n)
    assert best is not None  # candidates is never empty
    return best


def _tangent_basis(t: FloatArray) -> FloatArray:
    """Orthonormal ``(3, 2)`` basis of the plane orthogonal to the unit vector ``t``."""
    helper = np.eye(3)[int(np.argmin(np.abs(t)))]
    e1 = np.cross(t, helper)
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(t, e1)], axis=-1)


def refine_sampson(
    R: ArrayLike, t: ArrayLike, xy_a: ArrayLike, xy_b: ArrayLike, iterations: int = 50
) -> tuple[FloatArray, FloatArray, float]:
    """Minimise ``sum_k d_k^2`` (Sampson) over ``R = R0 exp3(w)``, ``t = (t0 + B b) / |.|``.

    Levenberg-Marquardt on the 5 parameters ``(w, b)`` with central-difference Jacobians
    (deterministic).

    Returns:
        ``(R, t_unit, rms)`` with ``rms`` the RMS Sampson distance (normalized units).
    """
    R = np.asarray(R, dtype=float)
    t = np.asarray(t, dtype=float) / np.linalg.norm(t)

    def unpack(p: FloatArray, R0: FloatArray, t0: FloatArray, B: FloatArray):
        Rn = R0 @ exp3(p[:3])
        tn = t0 + B @ p[3:]
        return Rn, tn / np.linalg.norm(tn)

    def residual(p, R0, t0, B):
        Rn, tn = unpack(p, R0, t0, B)
        return sampson_distance(essential_from_pose(Rn, tn), xy_a, xy_b)

    mu = 1e-3
    B = _tangent_basis(t)
    r = residual(np.zeros(5), R, t, B)
    cost = float(r @ r)
    h = 1e-7
    converged = False
    for _ in range(iterations):
        J = np.stack(
            [(residual(h * e, R, t, B) - residual(-h * e, R, t, B)) / (2 * h) for e in np.eye(5)],
            axis=-1,
        )
        g = J.T @ r
        A = J.T @ J
        improved = False
        for _ in range(10):
            step = np.linalg.solve(A + mu * np.diag(np.diag(A) + 1e-12), -g)
            r_new = residual(step, R, t, B)
            c_new = float(r_new @ r_new)
            if c_new < cost:
                R, t = unpack(step, R, t, B)
                B = _tangent_basis(t)
                r, mu, improved = r_new, max(mu / 3.0, 1e-12), True
                converged = cost - c_new <= 1e-12 * cost + 1e-30
                cost = c_new
                break
            mu *= 4.0
        if not improved or converged:
            break
    return R, t, float(np.sqrt(cost / len(r)))


#: Minimal 5-point subsets tried when ``N`` is small (all of them up to this count).
MAX_SUBSETS = 40
#: Initial solutions refined (lowest Sampson cost after cheirality).
MAX_REFINED = 10


def _initial_essentials(xy_a: FloatArray, xy_b: FloatArray) -> list[FloatArray]:
    """Deterministic initial ``E``: OpenCV LMEDS on all points, the 5-point solutions of evenly
    spread 5-point subsets (with few points the minimum of the Sampson cost is often not the
    LMEDS solution), and the linear 8-point estimate for ``N >= 8``."""
    n = len(xy_a)
    out: list[FloatArray] = []

    def add(E: FloatArray | None) -> None:
        if E is not None:
            out.extend(E[3 * i : 3 * i + 3] for i in range(len(E) // 3))

    add(cv2.findEssentialMat(xy_b, xy_a, np.eye(3), method=cv2.LMEDS)[0])
    subsets = list(itertools.combinations(range(n), 5))
    step = max(1, len(subsets) // MAX_SUBSETS)
    for idx in subsets[::step][:MAX_SUBSETS]:
        i = list(idx)
        add(cv2.findEssentialMat(xy_b[i], xy_a[i], np.eye(3), method=cv2.LMEDS)[0])
    if n >= 8:
        out.append(essential_linear(xy_a, xy_b))
    return out


def _refined_candidates(
    xy_a: FloatArray, xy_b: FloatArray
) -> list[tuple[FloatArray, FloatArray, float]]:
    """Refined ``(R, t, rms)`` of the distinct initial solutions.

    Each initial ``E`` gives its cheirality-selected ``(R, t)``; only those with every point in
    front of both cameras are kept, near-duplicates (rotation within 1e-4 rad and ``t`` within
    1e-4) dropped, and the :data:`MAX_REFINED` cheapest (Sampson cost on all points) refined by
    :func:`refine_sampson`.
    """
    n = len(xy_a)
    cands: list[tuple[float, FloatArray, FloatArray]] = []
    for E0 in _initial_essentials(xy_a, xy_b):
        R0, t0, nf = select_by_cheirality(decompose_essential(E0), xy_a, xy_b)
        if nf < n:
            continue
        if any(
            np.linalg.norm(log3(R0.T @ R)) < 1e-4 and np.linalg.norm(t0 - t) < 1e-4
            for _, R, t in cands
        ):
            continue
        d = sampson_distance(essential_from_pose(R0, t0), xy_a, xy_b)
        cands.append((float(d @ d), R0, t0))
    cands.sort(key=lambda c: c[0])
    return [refine_sampson(R0, t0, xy_a, xy_b) for _, R0, t0 in cands[:MAX_REFINED]]


def depth_dispersion(R: ArrayLike, t: ArrayLike, xy_a: ArrayLike, xy_b: ArrayLike) -> float:
    """``std(Z_b) / mean(Z_b)`` of the points triangulated with ``(R, t)`` (scale-free)."""
    z = triangulate_midpoint(make_pose(R, t), xy_a, xy_b).depth_b
    return float(np.std(z) / np.mean(z))


@dataclass(frozen=True)
class EssentialSolution:
    """Result of :func:`essential_pose`.

    Attributes:
        R: ``a_R_b``.
        t_unit: Unit translation ``a_t_b / |a_t_b|``.
        sampson_rms: RMS Sampson distance (normalized units).
        n_consistent: Number of distinct solutions (rotations more than 1 deg apart) whose
            residual is consistent with the noise; more than 1 means the choice relied on the
            compact-target rule.
    """

    R: FloatArray
    t_unit: FloatArray
    sampson_rms: float
    n_consistent: int


def essential_pose(
    xy_a: ArrayLike, xy_b: ArrayLike, degenerate_rms: float = 0.0, noise_rms: float = 0.0
) -> EssentialSolution:
    """``(R, t_unit)`` of ``a_T_b`` from the essential matrix, with degeneracy checks.

    With few points (6 has one redundant constraint beyond the 5 degrees of freedom) noise
    often leaves two distinct local minima of the Sampson cost with residuals at the noise level
    (typically ~30 deg apart). Among the cheirality-valid refined solutions with
    ``rms <= max(min rms, 3 noise_rms)`` the one with the most compact structure (lowest depth
    dispersion ``std(Z) / mean(Z)``, the target being small compared to its distance) is chosen.

    Args:
        xy_a, xy_b: Normalized points ``(N, 2)``, non-planar, with parallax.
        degenerate_rms: Residual (normalized units) at or below which a pure rotation or a
            homography is considered to explain the points.
        noise_rms: Std of the image noise (normalized units).

    Returns:
        The :class:`EssentialSolution`.

    Raises:
        DegenerateGeometryError: ``too_few_points`` (``N < 6``), ``pure_rotation`` (a rotation
            explains the points: no parallax), ``coplanar`` (a homography explains them),
            ``cheirality`` (no candidate puts all points in front of both cameras).
    """
    a = np.ascontiguousarray(xy_a, dtype=np.float64)
    b = np.ascontiguousarray(xy_b, dtype=np.float64)
    n = len(a)
    if n < MIN_POINTS_ESSENTIAL:
        raise DegenerateGeometryError(
            "too_few_points", f"essential matrix needs {MIN_POINTS_ESSENTIAL} points, got {n}", n
        )
    _, rot_rms = rotation_fit(a, b)
    if rot_rms <= degenerate_rms:
        raise DegenerateGeometryError(
            "pure_rotation", f"a pure rotation explains the points (rms {rot_rms:.2e})", rot_rms
        )
    _, h_rms = homography_fit(a, b)
    if h_rms <= degenerate_rms:
        raise DegenerateGeometryError(
            "coplanar", f"one homography explains the points (rms {h_rms:.2e})", h_rms
        )
    valid = [
        (R, t, rms)
        for R, t, rms in _refined_candidates(a, b)
        if select_by_cheirality([(R, t)], a, b)[2] == n
    ]
    if not valid:
        raise DegenerateGeometryError(
            "cheirality", "no essential-matrix solution puts all points in front of both cameras"
        )
    bound = max(min(rms for _, _, rms in valid), 3.0 * noise_rms)
    consistent = [c for c in valid if c[2] <= bound]
    R, t, rms = min(consistent, key=lambda c: depth_dispersion(c[0], c[1], a, b))
    distinct: list[FloatArray] = []
    for Rc, _, _ in consistent:
        if all(np.linalg.norm(log3(Rc.T @ Rd)) > np.deg2rad(1.0) for Rd in distinct):
            distinct.append(Rc)
    return EssentialSolution(R, t, rms, len(distinct))


def homography_pose(xy_a: ArrayLike, xy_b: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(R, t / d, n)`` of ``a_T_b`` from a homography of (nearly) coplanar points.

    The plane is ``n^T p_b = d`` in view ``b``. Candidates failing visibility are dropped; of the
    rest the one with the lowest Sampson error of all points wins, ties (within 1e-9) broken by
    the largest ``n_z`` (plane facing camera ``b``).

    Raises:
        DegenerateGeometryError: ``too_few_points`` (``N < 4``), ``cheirality``.
    """
    a = np.ascontiguousarray(xy_a, dtype=np.float64)
    b = np.ascontiguousarray(xy_b, dtype=np.float64)
    if len(a) < MIN_POINTS_HOMOGRAPHY:
        raise DegenerateGeometryError(
            "too_few_points",
            f"homography needs {MIN_POINTS_HOMOGRAPHY} points, got {len(a)}",
            len(a),
        )
    H, _ = homography_fit(a, b)
    if not np.all(np.isfinite(H)):
        raise DegenerateGeometryError("coplanar", "no homography could be fitted")
    _, Rs, ts, ns = cv2.decomposeHomographyMat(H, np.eye(3))
    keep = cv2.filterHomographyDecompByVisibleRefpoints(
        Rs, ns, b.reshape(-1, 1, 2).astype(np.float32), a.reshape(-1, 1, 2).astype(np.float32)
    )
    idx = range(len(Rs)) if keep is None else [int(i) for i in np.ravel(keep)]
    scored = []
    for i in idx:
        R, t, nv = Rs[i], ts[i].ravel(), ns[i].ravel()
        depth_b = 1.0 / (homogeneous(b) @ nv)
        if not np.all(depth_b > 0):
            continue
        d = sampson_distance(essential_from_pose(R, t), a, b)
        scored.append((round(float(np.sqrt(np.mean(d * d))), 9), -float(nv[2]), i))
    if not scored:
        raise DegenerateGeometryError("cheirality", "no homography decomposition is visible")
    i = min(scored)[2]
    return Rs[i], ts[i].ravel(), ns[i].ravel()


@dataclass(frozen=True)
class TwoViewResult:
    """Metric relative pose of two views and the structure it implies.

    Attributes:
        a_T_b: Pose of view ``b`` in view ``a`` ``(4, 4)``, scale from the depth prior.
        model: ``"essential" | "homography" | "rotation"``.
        points_a: Points in view ``a`` ``(N, 3)`` (for ``"rotation"``: placed at the prior
            depth in view ``b``, the structure being unobservable).
        structure_observable: False for ``"rotation"``.
        rotation_rms_px: RMS residual of the best pure rotation (the parallax).
        homography_rms_px: RMS symmetric transfer residual of the best homography.
        sampson_rms_px: RMS Sampson distance of the chosen model.
        planarity: ``s3 / s1`` of the reconstructed points (NaN for ``"rotation"``).
        n_solutions: Distinct noise-consistent solutions (1 unless the essential choice was
            ambiguous, see :func:`essential_pose`).
    """

    a_T_b: FloatArray
    model: Model
    points_a: FloatArray
    structure_observable: bool
    rotation_rms_px: float
    homography_rms_px: float
    sampson_rms_px: float
    planarity: float
    n_solutions: int = 1

    @property
    def depth_b(self) -> FloatArray:
        """Depths of the points in view ``b`` ``(N,)``."""
        R, t = self.a_T_b[:3, :3], self.a_T_b[:3, 3]
        return (self.points_a - t) @ R[:, 2]


def relative_pose(
    xy_a: ArrayLike,
    xy_b: ArrayLike,
    depth_prior_m: float,
    focal_px: float,
    degenerate_px: float,
    noise_px: float = 0.0,
) -> TwoViewResult:
    """Select the two-view model, estimate ``a_T_b`` and scale it by the depth prior.

    Order: too few points -> error; a pure rotation explains the points within
    ``degenerate_px`` -> ``"rotation"`` (``t = 0``, flagged unobservable structure); a
    homography does -> ``"homography"``; otherwise ``"essential"``.

    Args:
        xy_a, xy_b: Normalized points ``(N, 2)`` (only rows finite in both are used).
        depth_prior_m: ``Z*``, mean depth of the points in view ``b`` (m).
        focal_px: Focal length (px), to express residuals in pixels.
        degenerate_px: Residual threshold (px) of the degeneracy tests.
        noise_px: Std of the image noise (px), for the choice among noise-consistent
            essential solutions (:func:`essential_pose`).

    Returns:
        The :class:`TwoViewResult` (``points_a`` NaN for unused rows).

    Raises:
        DegenerateGeometryError: ``too_few_points`` (fewer than 6 valid correspondences) or
            ``cheirality``.
    """
    a_all = np.asarray(xy_a, dtype=float)
    b_all = np.asarray(xy_b, dtype=float)
    valid = np.all(np.isfinite(a_all), axis=-1) & np.all(np.isfinite(b_all), axis=-1)
    a, b = a_all[valid], b_all[valid]
    n = len(a)
    if n < MIN_POINTS_ESSENTIAL:
        raise DegenerateGeometryError(
            "too_few_points",
            f"two-view estimation needs {MIN_POINTS_ESSENTIAL} points, got {n}",
            n,
        )
    thr = degenerate_px / focal_px
    R_rot, rot_rms = rotation_fit(a, b)
    _, h_rms = homography_fit(a, b)
    mb = homogeneous(b)
    n_sol = 1
    pts = np.full((len(a_all), 3), np.nan)
    if rot_rms <= thr:
        p_b = mb * depth_prior_m  # unobservable structure: every point at the prior depth
        pts[valid] = p_b @ R_rot.T
        return TwoViewResult(
            make_pose(R_rot, np.zeros(3)),
            "rotation",
            pts,
            False,
            rot_rms * focal_px,
            h_rms * focal_px,
            float("nan"),
            float("nan"),
        )
    if h_rms <= thr:
        R, t_d, nv = homography_pose(a, b)
        z_b = 1.0 / (mb @ nv)  # depths for d = 1
        s = depth_prior_m / float(np.mean(z_b))
        t = s * t_d
        p_b = mb * (s * z_b)[:, None]
        d = sampson_distance(essential_from_pose(R, t_d), a, b)
        model: Model = "homography"
    else:
        sol = essential_pose(a, b, noise_rms=noise_px / focal_px)
        R, t_u, n_sol = sol.R, sol.t_unit, sol.n_consistent
        tri = triangulate_midpoint(make_pose(R, t_u), a, b)
        s = depth_prior_m / float(np.mean(tri.depth_b))
        t = s * t_u
        p_b = (tri.points_a * s - t) @ R  # R^T (p_a - t)
        d = sampson_distance(essential_from_pose(R, t_u), a, b)
        model = "essential"
    pts[valid] = p_b @ R.T + t
    return TwoViewResult(
        make_pose(R, t),
        model,
        pts,
        True,
        rot_rms * focal_px,
        h_rms * focal_px,
        float(np.sqrt(np.mean(d * d))) * focal_px,
        planarity(p_b),
        n_sol,
    )
