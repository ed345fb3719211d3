"""Control laws: agreement with an independent ViSP-convention reference, and convergence."""

import numpy as np
import pytest
import visp_reference as ref

from hybridvs.config import GainConfig, LawConfig, SaturationConfig
from hybridvs.config import load_scenario as _load
from hybridvs.geometry import pose_from_vector
from hybridvs.laws import registry
from hybridvs.laws.gain import gain_value, saturate
from hybridvs.laws.hybrid import hybrid_weights
from hybridvs.laws.linalg import pinv_solve
from hybridvs.metrics import summary
from hybridvs.runner import run_scenario

ROTATION = "scenarios/paper_rotation.toml"


def load_scenario(path, overrides=()):
    """The scenario on the ideal camera (the paper files default to the MuJoCo arm)."""
    return _load(path, ('backend="ideal"', *overrides))


GENERAL = "scenarios/paper_general.toml"

CASES = [
    ("ibvs", {"interaction": "current"}),
    ("ibvs", {"interaction": "desired"}),
    ("ibvs", {"interaction": "mean"}),
    ("ibvs", {"interaction": "current", "depth": "desired"}),
    ("pbvs", {"translation": "cd_t_c"}),
    ("pbvs", {"translation": "c_t_o"}),
    ("2.5d", {"reference_point": 0}),
    ("2.5d", {"reference_point": 4}),
    ("jtc", {}),
    ("jpc", {}),
    ("tmjc", {}),
    ("tmjc", {"tmjc_gain": "paper"}),
    ("pmjc", {}),
]

TABLE = {
    "interaction": "ibvs",
    "depth": "ibvs",
    "translation": "pbvs",
    "reference_point": "twohalfd",
    "tmjc_gain": "hybrid",
}


def overrides(law, opts, n_iter, gain=0.5):
    out = [
        f'law.name="{law}"',
        f"max_iterations={n_iter}",
        "stop.threshold=1e-12",
        f"law.gain.value={gain}",
    ]
    for k, v in opts.items():
        out.append(f"law.{TABLE[k]}.{k}={v!r}".replace("'", '"'))
    return tuple(out)


@pytest.mark.parametrize(("law", "opts"), CASES)
@pytest.mark.parametrize("path", [ROTATION, GENERAL])
def test_matches_visp_reference(law, opts, path):
    """Twists and camera poses agree with the reference to numerical precision."""
    n = 60
    gain = 0.5
    sc = load_scenario(path, overrides(law, opts, n, gain))
    res = run_scenario(sc)
    assert res.iterations[0] == n
    tw, poses = ref.run(
        law,
        opts,
        sc.task.initial.matrix(),
        sc.task.desired.matrix(),
        sc.target.array(),
        gain,
        sc.dt_s,
        n,
    )
    np.testing.assert_allclose(res.twist[:, 0], tw, atol=1e-10, rtol=1e-8)
    np.testing.assert_allclose(res.w_T_c[:, 0], poses, atol=1e-10)


@pytest.mark.parametrize("law", registry.names())
@pytest.mark.parametrize("path", [ROTATION, GENERAL])
def test_every_law_converges(law, path):
    sc = load_scenario(path, (f'law.name="{law}"',))
    s = summary(run_scenario(sc))
    assert s["converged"], s
    assert s["final_translation_error_m"] < 1e-3
    assert s["final_rotation_error_deg"] < 0.1


def test_paper_rotation_findings():
    """IBVS retreats along the optical axis; PBVS and 2.5D do not; JPC retreats far less."""
    retreat = {}
    for law in ("ibvs", "pbvs", "2.5d", "jpc"):
        s = summary(run_scenario(load_scenario(ROTATION, (f'law.name="{law}"',))))
        assert s["converged"]
        retreat[law] = s["camera_retreat_m"]
    assert retreat["ibvs"] > 0.03
    assert retreat["pbvs"] < 1e-6
    assert retreat["2.5d"] < 1e-3
    assert retreat["jpc"] < 0.5 * retreat["ibvs"]


def test_pbvs_cdtc_camera_path_is_straight():
    """Straight in continuous time; exp6 steps with rotation bend it by O(dt)."""
    s = summary(run_scenario(load_scenario(GENERAL, ('law.name="pbvs"',))))
    assert s["max_path_deviation_m"] < 0.01 * s["path_length_m"]
    assert s["path_length_ratio"] == pytest.approx(1.0, abs=1e-3)
    fine = summary(
        run_scenario(
            load_scenario(GENERAL, ('law.name="pbvs"', "dt_s=0.004", "max_iterations=20000"))
        )
    )
    assert fine["max_path_deviation_m"] < 0.15 * s["max_path_deviation_m"]


def test_tmjc_paper_gain_is_four_times_mean():
    base = load_scenario(GENERAL, ('law.name="tmjc"', "max_iterations=1"))
    paper = load_scenario(
        GENERAL, ('law.name="tmjc"', "max_iterations=1", 'law.hybrid.tmjc_gain="paper"')
    )
    v1 = run_scenario(base).twist[0, 0]
    v4 = run_scenario(paper).twist[0, 0]
    np.testing.assert_allclose(v4, 4 * v1, rtol=1e-12)


def test_adaptive_gain_formula():
    cfg = GainConfig(type="adaptive", at_zero=4.0, at_infinity=0.4, slope_at_zero=30.0)
    a, b, c = cfg.coefficients()
    assert (a, b, c) == pytest.approx((3.6, 30.0 / 3.6, 0.4))
    e = np.array([[0.0, 0.0], [0.1, -0.3]])
    lam = gain_value(cfg, e)
    assert lam[0] == pytest.approx(4.0)
    assert lam[1] == pytest.approx(3.6 * np.exp(-30 / 3.6 * 0.3) + 0.4)
    # slope at zero: d lambda / dx = -a b
    h = 1e-7
    slope = (gain_value(cfg, np.array([[h]]))[0] - 4.0) / h
    assert slope == pytest.approx(-30.0, rel=1e-4)


def test_saturation_scales_whole_twist():
    v = np.array([[0.4, 0.1, 0.0, 0.0, 1.4, 0.1]])
    out = saturate(v, SaturationConfig(max_linear_m_s=0.2, max_angular_rad_s=0.7))
    np.testing.assert_allclose(out, v * 0.5)
    small = np.array([[0.01, 0, 0, 0, 0, 0.01]])
    np.testing.assert_allclose(saturate(small, SaturationConfig()), small)


def test_pinv_threshold_and_damping():
    J = np.diag([2.0, 1e-9, 1.0])[None]
    e = np.array([[2.0, 1.0, 1.0]])
    np.testing.assert_allclose(pinv_solve(J, e), [[1.0, 0.0, 1.0]])
    damped = pinv_solve(J, e, damping=1.0)
    np.testing.assert_allclose(damped, [[2 * 2 / 5, 0.0, 0.5]])


def test_weight_modes():
    from hybridvs.config import WeightsConfig

    assert hybrid_weights(WeightsConfig(mode="importance", omega_2d=1, omega_3d=3), 0.0) == (
        0.25,
        0.75,
    )
    w0 = hybrid_weights(WeightsConfig(mode="schedule", tau_s=1.0, min_weight=0.1), 0.0)
    w_end = hybrid_weights(WeightsConfig(mode="schedule", tau_s=1.0, min_weight=0.1), 50.0)
    assert w0[1] == pytest.approx(0.9) and w_end[0] == pytest.approx(0.9)


@pytest.mark.parametrize("mode", ["importance", "schedule"])
def test_weighted_hybrid_converges(mode):
    sc = load_scenario(
        GENERAL,
        ('law.name="jpc"', f'law.hybrid.weights.mode="{mode}"', "law.hybrid.weights.omega_2d=3.0"),
    )
    res = run_scenario(sc)
    s = summary(res)
    assert s["converged"]
    lam1 = res.lambda1[: res.iterations[0], 0]
    if mode == "schedule":
        assert lam1[0] < 0.1 and lam1[-1] > 0.5
    else:
        assert np.allclose(lam1, 0.75)


def test_law_reports_missing_features():
    cfg = LawConfig(name="jpc")
    law = registry.make(cfg)
    from hybridvs.laws.base import Goal, Measurement

    P = np.array(load_scenario(ROTATION).target.points_m)
    goal = Goal.from_pose(pose_from_vector([0, 0, 0.6, 0, 0, 0])[None], P)
    meas = Measurement(
        xy=goal.xy.copy(),
        measured=np.ones((1, 6), bool),
        depth=goal.depth,
        c_T_o=np.full((1, 4, 4), np.nan),
    )
    out = law.compute(meas, goal)
    assert not out.ok[0] and np.all(out.twist == 0)


@pytest.mark.parametrize("law", ["ibvs", "pbvs", "jpc"])
def test_features_lost_stops_the_run(law):
    """Points outside the image are not measured with clip_to_image; when the law lacks what
    it needs the run stops with "features lost", and never moves on NaN."""
    over = (
        f'law.name="{law}"',
        "ideal.clip_to_image=true",
        "task.initial.translation_m=[0.33, 0.0, 0.6]",
        "max_iterations=50",
    )
    res = run_scenario(load_scenario(ROTATION, over))
    assert res.stop_reason[0] == "features lost"
    assert res.iterations[0] == 1
    assert np.all(res.twist == 0)
    cont = run_scenario(load_scenario(ROTATION, (*over, 'stop.on_feature_loss="continue"')))
    assert cont.stop_reason[0] == "max iterations"
    assert np.all(np.isfinite(cont.twist))


def test_partial_visibility_runs_on_what_it_has():
    """PBVS keeps servoing with 4 of 6 points measured (PnP on the visible ones)."""
    res = run_scenario(load_scenario(GENERAL, ('law.name="pbvs"', "ideal.clip_to_image=true")))
    s = summary(res)
    assert s["converged"] and s["features_lost"] >= 1
    assert res.measured[:, 0].sum(axis=-1).min() < 6
