"""Model-free hybrid servoing end to end through the runner (both backends)."""

import pytest

from hybridvs.cli import main
from hybridvs.config import load_scenario
from hybridvs.metrics import summary
from hybridvs.runner import run_scenario

TASKS = ["scenarios/paper_rotation.toml", "scenarios/paper_general.toml"]


def run(task, law, backend, *extra):
    over = (f'law.name="{law}"', f'backend="{backend}"', *extra)
    return summary(run_scenario(load_scenario(task, over)))


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("law", ["jtc-mf", "jpc-mf", "tmjc-mf", "pmjc-mf", "pbvs-mf"])
def test_model_free_converges_on_ideal_camera(task, law):
    s = run(task, law, "ideal")
    assert s["converged"], s
    assert s["final_translation_error_m"] < 1e-3 and s["final_rotation_error_deg"] < 0.1
    est = s["estimation"]
    assert est["mf_err_mm"]["max"] < 1.0 and est["mf_err_deg"]["max"] < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_model_free_jpc_converges_on_the_arm(task):
    s = run(task, "jpc-mf", "mujoco")
    assert s["converged"], s
    assert s["final_translation_error_m"] < 1e-3 and s["final_rotation_error_deg"] < 0.1
    est = s["estimation"]
    assert est["mf_err_mm"]["max"] < 2.0
    assert est["mf_goal_err_mm"]["final"] < 0.5  # refined from the ~2 mm two-view estimate
    assert "pose_err_mm" in est  # the model-based PnP error is reported too


def test_goal_refinement_matters_on_the_arm_estimate():
    """Without refinement the two-view goal keeps its initial error; with it, it shrinks."""
    task = TASKS[1]
    fixed = run(
        task,
        "jpc-mf",
        "ideal",
        "noise.pixel_std_px=0.3",
        "max_iterations=300",
        "model_free.refine_goal=false",
        "stop.threshold=0.5",
    )
    refined = run(
        task,
        "jpc-mf",
        "ideal",
        "noise.pixel_std_px=0.3",
        "max_iterations=300",
        "stop.threshold=0.5",
    )
    g_fixed = fixed["estimation"]["mf_goal_err_mm"]
    g_ref = refined["estimation"]["mf_goal_err_mm"]
    assert g_fixed["final"] == pytest.approx(g_fixed["median"])  # constant
    assert g_ref["final"] < 0.5 * g_fixed["final"]


def test_model_free_needs_six_points(tmp_path, capsys):
    pts = "target.points_m=[[-0.1,-0.1,0],[0.1,-0.1,0],[0.1,0.1,0],[-0.1,0.1,0],[0,0,-0.08]]"
    code = main(
        [
            "run",
            TASKS[0],
            "--law",
            "jpc-mf",
            "--backend",
            "ideal",
            "--set",
            pts,
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert code == 2
    assert "needs at least 6 points" in capsys.readouterr().err
