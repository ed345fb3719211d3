"""The paper tasks on the simulated UR5: every model-based law converges from rendered images,
to under 1 mm / 0.1 deg (ground truth), and the ideal camera's retreat findings hold."""

import pytest

from hybridvs.config import load_scenario
from hybridvs.laws import registry
from hybridvs.metrics import summary
from hybridvs.runner import run_scenario

TASKS = ["scenarios/paper_rotation.toml", "scenarios/paper_general.toml"]
MODEL_BASED = [n for n in registry.names() if not n.endswith("-mf")]


def run(task, law, backend):
    return summary(run_scenario(load_scenario(task, (f'law.name="{law}"', f'backend="{backend}"'))))


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("law", MODEL_BASED)
def test_converges_on_the_arm(task, law):
    s = run(task, law, "mujoco")
    assert s["converged"], s
    assert s["final_translation_error_m"] < 1e-3
    assert s["final_rotation_error_deg"] < 0.1
    ideal = run(task, law, "ideal")
    # the arm reproduces the ideal camera's retreat to within a few millimetres
    assert abs(s["camera_retreat_m"] - ideal["camera_retreat_m"]) < 5e-3
    assert s["iterations"] == pytest.approx(ideal["iterations"], rel=0.15)


@pytest.mark.slow
def test_mujoco_run_logs_joint_states(tmp_path):
    from hybridvs.cli import main

    out = tmp_path / "run"
    args = [
        "run",
        TASKS[0],
        "--backend",
        "mujoco",
        "--out",
        str(out),
        "--quiet",
        "--set",
        "max_iterations=20",
        "--no-figures",
        "--viewer",
        "none",
    ]
    assert main(args) == 0
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("q0", "q5", "dq0", "detected", "pose_err_mm", "pose_err_deg"):
        assert col in header


@pytest.mark.slow
def test_mujoco_runs_are_deterministic():
    over = (
        'law.name="jpc-mf"',
        'backend="mujoco"',
        "max_iterations=25",
        "model_free.odometry_linear_std_m_s=0.01",
    )
    a = run_scenario(load_scenario(TASKS[1], over))
    b = run_scenario(load_scenario(TASKS[1], over))
    c = run_scenario(load_scenario(TASKS[1], (*over, "seed=5")))
    assert (a.w_T_c == b.w_T_c).all() and (a.twist == b.twist).all()
    assert not (a.twist == c.twist).all()  # the odometry noise follows the seed
