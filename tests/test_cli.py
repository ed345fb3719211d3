"""The ``hybridvs`` CLI: outputs of a run, determinism, and bad input."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from hybridvs.cli import main
from hybridvs.config import load_scenario

SUMMARY_KEYS = {
    "converged",
    "stop_reason",
    "iterations",
    "final_pixel_rms",
    "final_translation_error_m",
    "final_rotation_error_deg",
    "camera_retreat_m",
    "path_length_ratio",
    "max_path_deviation_m",
    "min_border_margin_px",
    "features_lost",
    "max_feature_excursion_px",
    "wall_time_s",
    "iterations_per_second",
}
ROTATION = "scenarios/paper_rotation.toml"


def test_run_writes_outputs(tmp_path):
    out = tmp_path / "run"
    assert (
        main(["run", ROTATION, "--backend", "ideal", "--law", "ibvs", "--out", str(out), "--quiet"])
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["converged"] and summary["stop_reason"] == "converged"
    rows = list(csv.DictReader((out / "trajectory.csv").open()))
    assert len(rows) == summary["iterations"]
    for col in ("time_s", "c_T_o_tz", "w_T_c_tuz", "vz", "pixel_rms_px", "u5_px", "in_image5"):
        assert col in rows[0]
    assert float(rows[-1]["pixel_rms_px"]) == pytest.approx(summary["final_pixel_rms"])
    # the resolved scenario is saved and reloads to the same run settings
    saved = load_scenario(out / "scenario.toml")
    assert saved.law.name == "ibvs" and saved == load_scenario(
        ROTATION, ('law.name="ibvs"', 'backend="ideal"')
    )


def test_same_seed_same_run(tmp_path):
    args = [
        "run",
        ROTATION,
        "--backend",
        "ideal",
        "--quiet",
        "--set",
        "noise.pixel_std_px=0.5",
        "--set",
        "max_iterations=40",
    ]
    for name in ("a", "b"):
        assert main([*args, "--out", str(tmp_path / name)]) == 0
    c = [*args, "--set", "seed=7", "--out", str(tmp_path / "c")]
    assert main(c) == 0
    ta, tb, tc = ((tmp_path / n / "trajectory.csv").read_text() for n in "abc")
    assert ta == tb
    assert ta != tc


def test_default_out_dir_never_overwrites(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scen = str(Path(__file__).resolve().parent.parent / ROTATION)
    for _ in range(2):
        assert (
            main(["run", scen, "--quiet", "--backend", "ideal", "--set", "max_iterations=5"]) == 0
        )
    names = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert names == ["paper_rotation-jpc-ideal", "paper_rotation-jpc-ideal-2"]


def test_laws_lists_registry(capsys):
    assert main(["laws"]) == 0
    text = capsys.readouterr().out
    for name in (
        "ibvs",
        "pbvs",
        "2.5d",
        "jtc",
        "jpc",
        "tmjc",
        "pmjc",
        "law.ibvs.interaction",
        "law.hybrid.weights.mode",
        "law.hybrid.tmjc_gain",
    ):
        assert name in text


BAD = [
    # (what, extra args or file text, expected words in the one-line error)
    (
        "misspelt field",
        ["--set", "law.gian.value=1"],
        "law.gian: unknown field; did you mean 'gain'",
    ),
    ("wrong type", ["--set", 'dt_s="fast"'], "dt_s: must be a number"),
    ("non-positive dt", ["--set", "dt_s=0"], "dt_s: must be > 0"),
    ("non-positive focal", ["--set", "camera.focal_length_px=-5"], "camera.focal_length_px"),
    ("unknown law", ["--law", "ibvz"], "unknown law 'ibvz'"),
    ("bad literal", ["--set", 'law.ibvs.interaction="avg"'], "law.ibvs.interaction: must be one"),
    (
        "point behind camera",
        ["--set", "task.initial.translation_m=[0, 0, -0.5]"],
        "task.initial: target point",
    ),
    (
        "two rotations",
        ["--set", "task.initial.rpy_deg=[0, 0, 45]"],
        "give one rotation, not both theta_u_rad and rpy_deg",
    ),
    (
        "too few points",
        ["--law", "pbvs", "--set", "target.points_m=[[0,0,0],[0.1,0,0],[0,0.1,0]]"],
        "needs at least 4 points",
    ),
    (
        "reference point out of range",
        ["--law", "2.5d", "--set", "law.twohalfd.reference_point=9"],
        "law.twohalfd.reference_point",
    ),
    ("unknown backend", ["--set", 'backend="gazebo"'], "backend: must be one of"),
]


@pytest.mark.parametrize(("what", "extra", "expected"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, what, extra, expected):
    out = tmp_path / "run"
    code = main(["run", ROTATION, "--out", str(out), *extra])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("hybridvs: error:")
    assert expected in err, err
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_non_rotation_matrix(tmp_path, capsys):
    text = (
        Path(ROTATION)
        .read_text()
        .replace(
            "theta_u_rad = [0.0, 0.0, 0.7853981633974483]",
            "rotation_matrix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]",
        )
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "task.initial.rotation_matrix: not a rotation matrix" in err
    assert not (tmp_path / "o").exists()


def test_missing_required_field_and_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[task.initial]\ntranslation_m = [0, 0, 0.5]\n')
    assert main(["run", str(bad)]) == 2
    assert "task.desired: missing required field" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "cannot read scenario file" in capsys.readouterr().err


def test_existing_out_dir_is_kept(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "precious.txt").write_text("keep me")
    assert main(["run", ROTATION, "--backend", "ideal", "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert (out / "precious.txt").read_text() == "keep me"
    assert sorted(p.name for p in out.iterdir()) == ["precious.txt"]


def test_console_script_exit_status(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "hybridvs.cli", "run", ROTATION, "--law", "nope"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1


def test_ci_runs_the_readme_test_command():
    readme = Path("README.md").read_text()
    block = readme.split("<!-- ci-test-command -->")[1].split("<!-- /ci-test-command -->")[0]
    command = [ln for ln in block.strip().splitlines() if not ln.startswith("```")]
    assert command == ["pip install -e '.[test,ray]' && python -m pytest -q"]
    assert "ci-test-command" in Path(".ci/run").read_text()


def test_run_outputs_recording_and_figures(tmp_path):
    out = tmp_path / "run"
    assert (
        main(
            [
                "run",
                ROTATION,
                "--backend",
                "ideal",
                "--out",
                str(out),
                "--quiet",
                "--set",
                "max_iterations=30",
            ]
        )
        == 0
    )
    names = {p.name for p in out.iterdir()}
    assert {"recording.rrd", "image_trajectories.png", "velocity.png", "camera_path.png"} <= names
    assert out.stat().st_mode & 0o055, "run directory must not be private"
    bare = tmp_path / "bare"
    args = [
        "run",
        ROTATION,
        "--backend",
        "ideal",
        "--out",
        str(bare),
        "--quiet",
        "--viewer",
        "none",
        "--no-figures",
    ]
    assert main(args) == 0
    assert sorted(p.name for p in bare.iterdir()) == [
        "scenario.toml",
        "summary.json",
        "trajectory.csv",
    ]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_partial_table_keeps_the_fields_default():
    """Setting one field of a defaulted pose keeps the rest of that default (not the class's);
    naming another rotation parametrisation replaces the default's rotation."""
    moved = load_scenario(ROTATION, ("mujoco.target_in_world.translation_m=[0.4, 0.1, -0.2]",))
    assert moved.mujoco.target_in_world.translation_m == (0.4, 0.1, -0.2)
    assert moved.mujoco.target_in_world.rpy_deg == (180.0, 0.0, 0.0)  # the default's
    turned = load_scenario(ROTATION, ("mujoco.target_in_world.theta_u_rad=[3.0, 0.0, 0.0]",))
    assert turned.mujoco.target_in_world.theta_u_rad == (3.0, 0.0, 0.0)
    assert turned.mujoco.target_in_world.rpy_deg is None
    assert turned.mujoco.target_in_world.translation_m == (0.5, 0.12, -0.2)
