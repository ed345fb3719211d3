"""An independent, unbatched re-implementation of ViSP's vpServo + vpSimulatorCamera loop.

Written point by point with plain loops and Pinocchio's SE(3) maps, sharing no code with
``hybridvs`` so that the batched package implementation can be checked against it to numerical
precision. Formulas: ViSP's ``vpFeaturePoint``, ``vpFeatureTranslation(cdMc | cMo)``,
``vpFeatureThetaU(cdRc)``, ``vpFeatureDepth``; ``v = -lambda L^+ e`` with ``np.linalg.pinv``
(relative cut-off 1e-6); ``wMc <- wMc * exp(v dt)``.
"""

import numpy as np
import pinocchio as pin


def sinc(x):
    return 1.0 if abs(x) < 1e-8 else np.sin(x) / x


def Lw(tu):
    theta = np.linalg.norm(tu)
    if theta < 1e-12:
        return np.eye(3)
    u = tu / theta
    ux = pin.skew(u)
    return np.eye(3) + theta / 2 * ux + (1 - sinc(theta) / sinc(theta / 2) ** 2) * ux @ ux


def point_rows(x, y, Z):
    return np.array(
        [
            [-1 / Z, 0, x / Z, x * y, -(1 + x * x), y],
            [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x],
        ]
    )


def project_all(cMo, P):
    out = []
    for p in P:
        X = cMo[:3, :3] @ p + cMo[:3, 3]
        out.append((X[0] / X[2], X[1] / X[2], X[2]))
    return out


def features(law, opts, cMo, cdMo, P):
    """(e, L) of one law at one pose, ViSP style."""
    cur = project_all(cMo, P)
    des = project_all(cdMo, P)
    cdMc = cdMo @ np.linalg.inv(cMo)
    tu = pin.log3(cdMc[:3, :3])
    e_img = np.concatenate([[c[0] - d[0], c[1] - d[1]] for c, d in zip(cur, des, strict=True)])
    L_cur = np.vstack([point_rows(*c) for c in cur])
    L_des = np.vstack([point_rows(*d) for d in des])
    L_pose = np.zeros((6, 6))
    L_pose[:3, :3] = cdMc[:3, :3]
    L_pose[3:, 3:] = Lw(tu)
    e_pose = np.concatenate([cdMc[:3, 3], tu])
    if law == "ibvs":
        mode = opts.get("interaction", "current")
        if opts.get("depth", "true") == "desired":
            L_cur = np.vstack([point_rows(c[0], c[1], d[2]) for c, d in zip(cur, des, strict=True)])
        L = {"current": L_cur, "desired": L_des, "mean": 0.5 * (L_cur + L_des)}[mode]
        return e_img, L
    if law == "pbvs":
        if opts.get("translation", "cd_t_c") == "c_t_o":
            L = np.zeros((6, 6))
            L[:3, :3] = -np.eye(3)
            L[:3, 3:] = pin.skew(cMo[:3, 3])
            L[3:, 3:] = Lw(tu)
            return np.concatenate([cMo[:3, 3] - cdMo[:3, 3], tu]), L
        return e_pose, L_pose
    if law == "2.5d":
        k = opts.get("reference_point", 0)
        x, y, Z = cur[k]
        xs, ys, Zs = des[k]
        L = np.zeros((6, 6))
        L[:2] = point_rows(x, y, Z)
        L[2] = [0, 0, -1 / Z, -y, x, 0]
        L[3:, 3:] = Lw(tu)
        return np.array([x - xs, y - ys, np.log(Z / Zs), *tu]), L
    e = np.concatenate([e_img, e_pose])
    J = np.vstack([L_cur, L_pose])
    if law in ("tmjc", "pmjc"):
        J = 0.5 * (J + np.vstack([L_des, np.eye(6)]))
    return e, J


def run(law, opts, c0Mo, cdMo, P, lam, dt, n_iter):
    """Twists and camera poses of ``n_iter`` iterations (no stop rule, no saturation)."""
    wMc = np.linalg.inv(c0Mo)
    twists, poses = [], []
    for _ in range(n_iter):
        cMo = np.linalg.inv(wMc)
        e, L = features(law, opts, cMo, cdMo, P)
        if law in ("jtc", "tmjc"):
            factor = 4.0 if opts.get("tmjc_gain") == "paper" else 1.0
            v = -lam * factor * L.T @ e
        else:
            v = -lam * np.linalg.pinv(L, rcond=1e-6) @ e
        poses.append(wMc.copy())
        twists.append(v)
        wMc = wMc @ pin.exp6(pin.Motion(v * dt)).homogeneous
    return np.array(twists), np.array(poses)
