"""Viewer, figures and progress bar: recordings verify and hold the layout, PNGs are drawn."""

from __future__ import annotations

import dataclasses
import io
import os
import re
import subprocess
from pathlib import Path

os.environ["CI"] = "1"  # rerun analytics off (re_analytics skips CI); also quiets progress bars
os.environ.pop("FORCE_RERUN_ANALYTICS", None)

import numpy as np
import pytest

from hybridvs.backends.base import Observation
from hybridvs.config import Scenario, load_scenario
from hybridvs.errors import HybridVSError
from hybridvs.laws.base import LawOutput, Measurement
from hybridvs.metrics import summary
from hybridvs.outputs import write_run
from hybridvs.runner import RunResult, run_scenario
from hybridvs.viz import rerun_log
from hybridvs.viz.callbacks import chain_callbacks
from hybridvs.viz.figures import comparison_figure, write_figures
from hybridvs.viz.progress import Progress, format_bar, progress_enabled
from hybridvs.viz.rerun_log import RECORDING_NAME, RerunLogger, make_logger, view_run

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "paper_general.toml"
ITERATIONS = 40


def small_scenario(law: str = "jpc") -> Scenario:
    return load_scenario(
        SCENARIO, (f"max_iterations={ITERATIONS}", f'law.name="{law}"', 'backend="ideal"')
    )


def rerun_cli() -> str:
    try:
        return rerun_log.rerun_executable()
    except HybridVSError:
        pytest.skip("the rerun CLI is not installed")


def rrd_entities(path: Path) -> set[str]:
    """Entity paths of a recording, read back with ``rerun rrd print``."""
    proc = subprocess.run(
        [rerun_cli(), "rrd", "print", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "CI": "1"},
        check=True,
    )
    return set(re.findall(r" - (/\S*) - data columns", proc.stdout))


def verify(path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [rerun_cli(), "rrd", "verify", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "CI": "1"},
    )


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Scenario, RunResult]:
    """A short run written as the CLI does: write_run with the recording and figures."""
    out = tmp_path_factory.mktemp("runs") / "general-jpc"
    scenario = small_scenario()
    logger = make_logger(scenario, "save", out)
    assert isinstance(logger, RerunLogger)
    try:
        result = run_scenario(scenario, on_iteration=logger.on_iteration)
        write_run(
            out,
            scenario,
            result,
            summary(result),
            extra_writers=(logger.write_into, lambda d: write_figures(result, scenario, d)),
        )
    finally:
        logger.close()
    return out, scenario, result


def test_saved_recording_verifies(saved_run: tuple[Path, Scenario, RunResult]) -> None:
    out, _, _ = saved_run
    rrd = out / RECORDING_NAME
    assert rrd.is_file() and rrd.stat().st_size > 10_000
    proc = verify(rrd)
    assert proc.returncode == 0, proc.stderr
    assert "verified without error" in proc.stdout + proc.stderr
    # The partial file next to the run directory was moved, not copied.
    assert not list(out.parent.glob(".*.part"))


def test_saved_recording_holds_the_layout(saved_run: tuple[Path, Scenario, RunResult]) -> None:
    out, _, result = saved_run
    entities = rrd_entities(out / RECORDING_NAME)
    expected = {
        "/world",
        "/world/camera",
        "/world/camera/image",
        "/world/camera/image/background",
        "/world/camera/image/border",
        "/world/camera/image/measured",
        "/world/camera/image/projected",
        "/world/camera/image/desired",
        "/world/camera/image/tracks/seg0000",
        "/world/camera_path/seg0000",
        "/world/target/points",
        "/world/goal",
        "/world/goal/frustum",
        "/world/straight_line",
        "/plots/error/error_norm",
        "/plots/error/pixel_rms_px",
        "/plots/twist",
        "/plots/weights",
        "/plots/gain",
    }
    assert expected <= entities, expected - entities
    assert "/viewport" in entities  # the blueprint came along
    # No arm without joint positions, no rendered image on the ideal camera.
    assert not any(e.startswith("/arm") for e in entities)
    assert "/world/camera/image/rgb" not in entities
    # Short run: one segment per growing line.
    assert int(result.iterations[0]) < rerun_log.SEGMENT
    segs = {e for e in entities if "/tracks/" in e or "/camera_path/" in e}
    assert segs == {"/world/camera/image/tracks/seg0000", "/world/camera_path/seg0000"}


def test_segments_cover_the_whole_line() -> None:
    line = rerun_log._Segments("tracks", length=8)
    last: dict[str, np.ndarray] = {}
    for k in range(30):
        entity, seg = line.add(np.array([[k, -k]], dtype=float))
        assert seg.shape[0] == 1 and 1 <= seg.shape[1] <= 8
        last[entity] = seg[0]
    # What the viewer shows at the end: the latest value of each segment entity.
    # 8 points in the first segment, 7 new ones in each next: ceil((30 - 1) / 7) segments.
    assert list(last) == [f"tracks/seg{i:04d}" for i in range(5)]
    joined = np.concatenate([last[e][1:] if i else last[e] for i, e in enumerate(last)])
    assert np.array_equal(joined[:, 0], np.arange(30))


def test_mode_none_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "run"
    scenario = small_scenario()
    logger = make_logger(scenario, "none", out)
    assert logger is None
    assert chain_callbacks(None) is None
    result = run_scenario(scenario, on_iteration=chain_callbacks(logger))
    write_run(out, scenario, result, summary(result))
    assert not (out / RECORDING_NAME).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert not list(tmp_path.rglob("*.rrd*"))


def test_unknown_mode_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(HybridVSError, match="--viewer"):
        make_logger(small_scenario(), "window", tmp_path / "run")


def test_failed_run_leaves_no_partial_recording(tmp_path: Path) -> None:
    scenario = small_scenario()
    logger = make_logger(scenario, "save", tmp_path / "run")
    assert logger is not None and logger.recording_path is not None
    run_scenario(dataclasses.replace(scenario, max_iterations=3), on_iteration=logger.on_iteration)
    assert logger.recording_path.exists()
    logger.close()
    assert list(tmp_path.iterdir()) == []


def _fake_observation(scenario: Scenario, k: int) -> tuple[Observation, LawOutput]:
    """One observation as the MuJoCo backend gives it: image, joint positions and velocities."""
    intr = scenario.camera.intrinsics()
    n = len(scenario.target.array())
    uv = np.tile([[300.0 + k, 200.0]], (1, n, 1)) + np.arange(n)[None, :, None] * 20.0
    c_T_o = scenario.task.initial.matrix()[None]
    image = np.zeros((intr.height, intr.width, 3), dtype=np.uint8)
    image[100:200, 100:300] = (200, 30, 30)
    obs = Observation(
        measurement=Measurement(
            xy=intr.to_normalized(uv),
            measured=np.ones((1, n), bool),
            depth=np.ones((1, n)),
            c_T_o=c_T_o,
        ),
        uv_px=uv,
        true_uv_px=uv,
        in_image=np.ones((1, n), bool),
        true_w_T_c=np.eye(4)[None],
        true_c_T_o=c_T_o,
        extras={
            "q": np.full((1, 6), 0.1 * k),
            "dq": np.full((1, 6), 0.1),
            "sigma_min": np.array([0.2]),
        },
        image=image,
    )
    out = LawOutput(
        twist=np.full((1, 6), 0.01),
        error=np.ones((1, 2 * n + 6)),
        gain=np.array([0.5]),
        lambda1=np.array([1.0]),
        lambda2=np.array([1.0]),
        ok=np.array([True]),
    )
    return obs, out


def test_arm_image_and_joint_velocities_are_logged(tmp_path: Path) -> None:
    scenario = dataclasses.replace(small_scenario(), backend="mujoco")
    out = tmp_path / "run"
    out.mkdir()
    with RerunLogger(scenario, "save", out) as logger:
        for k in range(3):
            logger.on_iteration(k, *_fake_observation(scenario, k))
        rrd = logger.write_into(out)
    assert rrd == out / RECORDING_NAME
    assert verify(rrd).returncode == 0
    entities = rrd_entities(rrd)
    joints = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
    expected = {f"/arm/joint_states/{j}_joint" for j in joints}
    expected |= {"/arm", "/world/camera/image/rgb", "/plots/dq", "/plots/extras/sigma_min"}
    assert expected <= entities, expected - entities
    assert any(e.startswith("/arm/ur5/visual_geometries/") for e in entities)
    assert "/world/camera/image/background" not in entities


def test_view_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(HybridVSError, match=r"no recording\.rrd"):
        view_run(tmp_path)
    with pytest.raises(HybridVSError, match="does not exist"):
        view_run(tmp_path / "missing")
    (tmp_path / RECORDING_NAME).write_bytes(b"")
    monkeypatch.setattr(rerun_log.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(HybridVSError, match="no display"):
        view_run(tmp_path)
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(rerun_log, "rerun_executable", lambda: "echo")
    proc = view_run(tmp_path, wait=True)
    assert proc.args == ["echo", str(tmp_path / RECORDING_NAME)]
    assert proc.returncode == 0


def test_spawn_without_display_is_a_clear_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(rerun_log.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(HybridVSError, match="needs a display"):
        make_logger(small_scenario(), "spawn", tmp_path / "run")
    assert list(tmp_path.iterdir()) == []


def png_stats(path: Path) -> tuple[float, float]:
    """(pixel standard deviation, fraction of non-white pixels) of a PNG."""
    from PIL import Image

    with Image.open(path) as im:
        a = np.asarray(im.convert("L"), dtype=float)
    return float(a.std()), float(np.mean(a < 250))


def test_run_figures_are_drawn(saved_run: tuple[Path, Scenario, RunResult]) -> None:
    out, _, _ = saved_run
    for name in ("image_trajectories.png", "velocity.png", "camera_path.png"):
        std, ink = png_stats(out / name)
        assert std > 10 and 0.02 < ink < 0.6, (name, std, ink)


def test_comparison_figure(tmp_path: Path, saved_run: tuple[Path, Scenario, RunResult]) -> None:
    _, _, result = saved_run
    other = run_scenario(small_scenario("ibvs"))
    path = comparison_figure({"jpc": result, "ibvs": other}, "two laws", tmp_path / "cmp.png")
    std, ink = png_stats(path)
    assert std > 10 and ink > 0.02
    from PIL import Image

    with Image.open(path) as im:
        w, h = im.size
    assert h > 1.2 * 3.3 * 90 and w > 10 * 90  # two rows of three panels at 90 dpi


def test_progress_quiet_when_not_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.delenv("CI", raising=False)
    assert not progress_enabled(io.StringIO())
    assert progress_enabled(Tty())
    monkeypatch.setenv("CI", "true")
    assert not progress_enabled(Tty())
    stream = Tty()
    with Progress(10, "run", stream=stream) as bar:
        for k in range(10):
            bar.on_iteration(k)
    assert stream.getvalue() == ""
    assert bar.done == 10


def test_progress_draws_when_enabled() -> None:
    stream = io.StringIO()
    with Progress(4, "sweep", stream=stream, enabled=True) as bar:
        for _ in range(4):
            bar.update()
    text = stream.getvalue()
    assert text.endswith("\n") and "sweep [" in text and "4/4" in text
    assert format_bar(5, 10, 1.0, width=10).startswith("[#####-----] 5/10")


def test_chain_callbacks_calls_each_in_order() -> None:
    calls: list[tuple[str, int]] = []

    def a(k: int, obs: object, out: object) -> None:
        calls.append(("a", k))

    def b(k: int, obs: object, out: object) -> None:
        calls.append(("b", k))

    assert chain_callbacks(None, a) is a
    chained = chain_callbacks(a, None, b)
    assert chained is not None
    chained(3, None, None)  # type: ignore[arg-type]
    assert calls == [("a", 3), ("b", 3)]
