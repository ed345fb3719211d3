"""Benchmark suites: loading and validation, planning, statistics, execution, resume, report."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from hybridvs.bench import load_suite, plan_suite, run_suite, wilson_interval
from hybridvs.bench.cli import add_bench_parser, cmd_bench
from hybridvs.bench.cli import main as bench_main
from hybridvs.bench.execute import run_chunk
from hybridvs.bench.perception import PerceivedLaw, PerceptionSpec
from hybridvs.bench.stats import median, quantile
from hybridvs.bench.store import TIMING_FIELDS, ResultStore
from hybridvs.config import load_scenario
from hybridvs.errors import HybridVSError, ScenarioError
from hybridvs.laws import registry
from hybridvs.laws.base import Goal
from hybridvs.metrics import task_metrics
from hybridvs.runner import make_backend, run_loop, run_scenario, task_poses

ROOT = Path(__file__).resolve().parents[1]
SCEN = ROOT / "scenarios"

#: A quick suite: 2 laws x (1 fixed case + 6 random tasks + a 2-level latency sweep).
QUICK = f"""
name = "quick"
scenario = "{(SCEN / "paper_general.toml").as_posix()}"
laws = ["jpc", "ibvs"]
backends = ["ideal"]
set = ["ideal.clip_to_image=true", "max_iterations=600", "stop.threshold=0.5"]
batch_size = 4

[success]
max_translation_error_m = 0.01
max_rotation_error_deg = 1.0

[[cases]]
name = "rotation"
scenario = "{(SCEN / "paper_rotation.toml").as_posix()}"

[[cases]]
name = "random"
random = {{ n = 6, seed = 40, max_rotation_deg = 30.0, max_translation_m = 0.1 }}

[[sweeps]]
name = "latency"
values = [0, 2]
random = {{ n = 2, seed = 50, max_rotation_deg = 20.0, max_translation_m = 0.05 }}
set = ["perception.latency_frames={{value}}"]
"""


def write_suite(tmp_path: Path, text: str = QUICK, name: str = "quick.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def comparable(records: list[dict]) -> list[dict]:
    """Records without timing or chunk bookkeeping, sorted by run id."""
    drop = TIMING_FIELDS | {"chunk_id", "chunk_runs", "chunk_iterations"}
    return sorted(
        ({k: v for k, v in r.items() if k not in drop} for r in records),
        key=lambda r: r["run_id"],
    )


# --- statistics --------------------------------------------------------------------------------


def test_wilson_interval_known_values() -> None:
    # Reference values (Newcombe 1998, Table I, method 3): 81/263 -> [0.2553, 0.3662].
    lo, hi = wilson_interval(81, 263)
    assert lo == pytest.approx(0.2553, abs=5e-5) and hi == pytest.approx(0.3662, abs=5e-5)
    lo, hi = wilson_interval(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.1611, abs=5e-5)
    lo, hi = wilson_interval(20, 20)
    assert hi == 1.0 and lo == pytest.approx(1 - 0.1611, abs=5e-5)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_wilson_interval_covers_the_proportion() -> None:
    for n in (1, 5, 30, 200):
        for k in range(0, n + 1, max(1, n // 7)):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_median_and_quantile() -> None:
    assert median([3.0, 1.0, None, float("nan"), 2.0]) == 2.0
    assert median([1.0, 4.0]) == 2.5
    assert median([]) is None
    x = [5.0, 1.0, 3.0, 2.0, 4.0]
    assert quantile(x, 0.25) == pytest.approx(float(np.quantile(x, 0.25)))


# --- suite loading -----------------------------------------------------------------------------


def test_named_suites_load_and_plan() -> None:
    for name in ("paper", "canonical", "montecarlo", "robustness"):
        suite = load_suite(name)
        chunks = plan_suite(suite, ("ideal",))
        ids = [r.run_id for c in chunks for r in c.runs]
        assert len(ids) == len(set(ids)) > 0
        assert all(r.backend == "ideal" for c in chunks for r in c.runs)
    canonical = load_suite("canonical")
    levels = [c.level for c in canonical.all_cases() if c.group == "rot_z"]
    assert levels == [0, 30, 60, 90, 120, 150, 180]


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t.replace('laws = ["jpc", "ibvs"]', 'laws = ["jpc", "nope"]'), "laws[1]"),
        (lambda t: t.replace("batch_size = 4", "batch_size = 0"), "batch_size"),
        (lambda t: t.replace("n = 6,", "n = 0,"), "cases[1].random.n"),
        (lambda t: t.replace("n = 6,", "m = 6,"), "cases[1].random.m"),
        (lambda t: t.replace('name = "random"', 'name = "rotation"'), "cases[1].name"),
        (lambda t: t.replace("max_iterations=600", "max_iterations=-1"), "max_iterations"),
        (lambda t: t.replace("{value}", "3"), "sweeps[0].set"),
        (
            lambda t: t.replace("perception.latency_frames", "perception.latency_frame"),
            "perception.latency_frame",
        ),
        (
            lambda t: t.replace("max_rotation_error_deg = 1.0", "max_rotation_error_deg = -1"),
            "success.max_rotation_error_deg",
        ),
        (lambda t: t + '\n[[cases]]\nname = "x"\nlaws = ["jpc", "jpcc"]\n', "cases[2].laws[1]"),
    ],
)
def test_bad_suite_is_one_clear_error_naming_the_field(tmp_path, edit, field) -> None:
    path = write_suite(tmp_path, edit(QUICK))
    with pytest.raises(ScenarioError) as info:
        plan_suite(load_suite(path))
    msg = str(info.value)
    assert field in msg and "\n" not in msg


def test_unknown_suite_name_lists_known_ones() -> None:
    with pytest.raises(ScenarioError, match=r"known suites: .*canonical"):
        load_suite("no-such-suite")


def test_optional_laws_are_gated_on_the_registry(tmp_path) -> None:
    text = QUICK.replace(
        'laws = ["jpc", "ibvs"]', 'laws = ["jpc"]\noptional_laws = ["ibvs", "not-yet-written"]'
    )
    suite = load_suite(write_suite(tmp_path, text))
    assert suite.active_laws() == (["jpc", "ibvs"], ["not-yet-written"])


def test_run_ids_are_stable_and_hash_tracks_the_configuration(tmp_path) -> None:
    a = plan_suite(load_suite(write_suite(tmp_path, QUICK, "a.toml")))
    b = plan_suite(load_suite(write_suite(tmp_path, QUICK, "b.toml")))
    runs_a = {r.run_id: r.config_hash for c in a for r in c.runs}
    assert runs_a == {r.run_id: r.config_hash for c in b for r in c.runs}
    assert "quick/random/jpc/ideal/43" in runs_a
    changed = QUICK.replace("max_iterations=600", "max_iterations=601")
    c = plan_suite(load_suite(write_suite(tmp_path, changed, "c.toml")))
    assert all(runs_a[r.run_id] != r.config_hash for ch in c for r in ch.runs)


# --- execution -----------------------------------------------------------------------------------


def test_bad_suite_errors_before_any_run(tmp_path) -> None:
    path = write_suite(tmp_path, QUICK.replace("n = 6,", "n = 6, bogus = 1,"))
    out = tmp_path / "out"
    args = argparse.Namespace(
        suite=str(path),
        backend=None,
        executor="local",
        address=None,
        jobs=1,
        out=str(out),
        quiet=True,
    )
    with pytest.raises(ScenarioError, match=r"cases\[1\]\.random\.bogus"):
        cmd_bench(args)
    assert not out.exists()
    assert bench_main([str(path), "--out", str(out), "--quiet"]) == 2
    assert not out.exists()


def test_quick_suite_runs_reports_and_resumes(tmp_path) -> None:
    suite = load_suite(write_suite(tmp_path))
    out = tmp_path / "out"
    first = run_suite(suite, out, jobs=1, log=None)
    n = 2 * (1 + 6 + 2 * 2)
    assert len(first.records) == len(first.ran) == n and not first.reused
    assert sum(r["success"] for r in first.records) >= n - 2  # easy tasks
    lines = (out / "results.csv").read_text().splitlines()
    assert len(lines) == n + 1 and lines[0].startswith("run_id,config_hash")
    report = (out / "report.md").read_text()
    assert "### Case `random`" in report and "### Sweep `latency`" in report
    assert "| jpc |" in report and "Wilson" in report
    assert (out / "figures" / "latency_ideal.png").stat().st_size > 1000

    # Every run is done: nothing runs again.
    again = run_suite(suite, out, jobs=1, log=None)
    assert again.ran == [] and len(again.reused) == n and again.chunks_run == 0

    # Lose three records (as a crash would) and tear the last line.
    store = ResultStore(out)
    text = store.jsonl.read_text().splitlines()
    lost = [json.loads(line)["run_id"] for line in text[3:6]]
    kept = text[:3] + text[6:]
    store.jsonl.write_text("\n".join(kept) + "\n" + kept[-1][: len(kept[-1]) // 2])
    torn = json.loads(kept[-1])["run_id"]
    resumed = run_suite(suite, out, jobs=2, log=None)
    assert sorted(resumed.ran) == sorted(lost)  # the torn line was a duplicate: still done
    assert torn not in resumed.ran
    assert comparable(resumed.records) == comparable(first.records)
    assert len(ResultStore(out).load()) == n


GROUPED = f"""
name = "grouped"
scenario = "{(SCEN / "paper_general.toml").as_posix()}"
laws = ["jpc"]
backends = ["ideal"]
set = ["max_iterations=400"]

[success]
max_translation_error_m = 0.01
max_rotation_error_deg = 1.0
""" + "".join(
    f"""
[[cases]]
name = "noise={sigma}"
group = "noise"
level = {sigma}
label = "pixel noise std (px)"
random = {{ n = 2, seed = 60, max_rotation_deg = 20.0, max_translation_m = 0.05 }}
set = ["noise.pixel_std_px={sigma}", "stop.threshold={0.5 + 2.5 * sigma}"]
"""
    for sigma in (0.0, 0.5)
)


def test_cases_grouped_by_hand_report_as_one_sweep(tmp_path) -> None:
    """Cases sharing a group and carrying levels (a setting that follows the level, such as
    the stop threshold of a noise level) are reported like a sweep, on their own axis label."""
    suite = load_suite(write_suite(tmp_path, GROUPED, "grouped.toml"))
    assert [c.group for c in suite.all_cases()] == ["noise", "noise"]
    out = tmp_path / "out"
    res = run_suite(suite, out, jobs=1, log=None)
    assert len(res.records) == 4
    assert {r["level"] for r in res.records} == {0.0, 0.5}
    report = (out / "report.md").read_text()
    assert "### Sweep `noise`" in report and "Success against pixel noise std (px)" in report
    assert "### Case `noise" not in report


def test_batched_runs_match_runs_alone() -> None:
    base = load_scenario(
        SCEN / "paper_general.toml",
        ('backend="ideal"', "ideal.clip_to_image=true", "max_iterations=400"),
    )
    from hybridvs.bench.plan import Chunk, RunSpec, config_hash
    from hybridvs.bench.suite import SuccessCriteria
    from hybridvs.tasks import random_scenarios

    tasks = random_scenarios(base, 3, seed=3, max_rotation_deg=60, max_translation_m=0.2)
    for law in registry.names():
        if getattr(registry.get(law), "model_free", False) and law != "jpc-mf":
            continue  # one model-free law is enough (they are ~100x slower)
        runs = tuple(
            RunSpec(
                f"t/{law}/{s.seed}",
                "t",
                "c",
                "c",
                None,
                law,
                "ideal",
                s.seed,
                s.with_law(law),
                PerceptionSpec(),
                SuccessCriteria(),
                config_hash(s.with_law(law), PerceptionSpec(), SuccessCriteria()),
            )
            for s in tasks
        )
        batched = run_chunk(Chunk("b", runs))
        for rec, run in zip(batched, runs, strict=True):
            alone = task_metrics(run_scenario(run.scenario), 0)
            assert rec["iterations"] == alone["iterations"], law
            assert rec["stop_reason"] == alone["stop_reason"], law
            for key, v in alone.items():
                if isinstance(v, float):
                    assert rec[key] == v, (law, key)  # bit-identical: no batch dependence


# --- perception model ---------------------------------------------------------------------------


def _perceived_run(
    spec: PerceptionSpec, law: str = "jpc", seed: int = 0, task: str = "paper_rotation.toml"
):
    sc = load_scenario(SCEN / task, (f'law.name="{law}"', 'backend="ideal"'))
    c0, cd = task_poses([sc])
    seeds = np.array([seed])
    backend = make_backend(sc, c0, seeds)
    goal = Goal.from_pose(cd, sc.target.array())
    wrapped = PerceivedLaw(
        registry.make(sc.law), spec, sc.camera.intrinsics(), sc.target.array(), seeds
    )
    return run_loop(sc, backend, wrapped, goal), sc


def test_identity_perception_reproduces_the_plain_run() -> None:
    res, sc = _perceived_run(PerceptionSpec(latency_frames=0))
    plain = run_scenario(sc)
    assert np.array_equal(res.twist, plain.twist)


def test_latency_delays_the_command() -> None:
    L = 3
    res, sc = _perceived_run(PerceptionSpec(latency_frames=L))
    law = registry.make(sc.law)
    goal = Goal.from_pose(task_poses([sc])[1], sc.target.array())
    for k in (0, 2, 10, 40):
        # The command at frame k is the plain law on the image of frame max(0, k - L).
        seen = make_backend(sc, res.c_T_o[max(0, k - L)], np.array([0])).observe()
        expected = law.compute(seen.measurement, goal, k * sc.dt_s).twist
        assert np.allclose(res.twist[k], expected, atol=1e-12), k
    assert not np.allclose(res.twist[10], run_scenario(sc).twist[10])
    assert res.converged[0]


def test_intrinsics_error_keeps_the_fixed_point_and_changes_the_path() -> None:
    spec = PerceptionSpec(focal_error_rel=0.2, principal_point_error_px=(15.0, -10.0))
    res, sc = _perceived_run(spec, law="pbvs", task="paper_general.toml")
    plain = run_scenario(sc)
    m = task_metrics(res, 0)
    assert res.converged[0] and m["final_translation_error_m"] < 2e-3
    n = min(res.iterations[0], plain.iterations[0])
    assert np.abs(res.w_T_c[:n, 0, :3, 3] - plain.w_T_c[:n, 0, :3, 3]).max() > 1e-3


def test_dropout_is_seeded_and_reaches_the_law() -> None:
    spec = PerceptionSpec(dropout_prob=0.3)
    law = PerceivedLaw(
        registry.make(load_scenario(SCEN / "paper_rotation.toml", ('backend="ideal"',)).law),
        spec,
        load_scenario(SCEN / "paper_rotation.toml", ('backend="ideal"',)).camera.intrinsics(),
        load_scenario(SCEN / "paper_rotation.toml", ('backend="ideal"',)).target.array(),
        np.array([1, 2]),
    )
    sc = load_scenario(SCEN / "paper_rotation.toml", ('backend="ideal"',))
    c0, _ = task_poses([sc, sc])
    obs = make_backend(sc, c0, np.array([1, 2])).observe()
    masks = np.stack([law.perceive(obs.measurement).measured for _ in range(200)])
    rate = 1 - masks.mean()
    assert 0.25 < rate < 0.35
    assert not np.array_equal(masks[:, 0], masks[:, 1])  # per-run streams
    again = PerceivedLaw(law.law, spec, law.true_intrinsics, law.points_o, np.array([1, 2]))
    assert np.array_equal(again.perceive(obs.measurement).measured, masks[0])


def test_perception_spec_validation() -> None:
    from hybridvs.dataload import from_dict

    with pytest.raises(ScenarioError, match=r"perception\.dropout_prob"):
        from_dict(PerceptionSpec, {"dropout_prob": 1.0}, "perception")
    with pytest.raises(ScenarioError, match="latency_frames"):
        from_dict(PerceptionSpec, {"latency_frames": -1}, "perception")


# --- CLI function ---------------------------------------------------------------------------


def test_cli_function_runs_a_suite(tmp_path, capsys) -> None:
    parser = argparse.ArgumentParser(prog="hybridvs")
    add_bench_parser(parser.add_subparsers(dest="command", required=True))
    path = write_suite(tmp_path, QUICK.replace("n = 6,", "n = 2,"))
    out = tmp_path / "cli"
    args = parser.parse_args(["bench", str(path), "--out", str(out), "--jobs", "1"])
    assert args.func(args) == 0
    printed = capsys.readouterr().out
    assert "succeeded" in printed and str(out / "report.md") in printed
    assert (out / "report.md").exists()
    with pytest.raises(HybridVSError, match="--address needs --executor ray"):
        cmd_bench(parser.parse_args(["bench", str(path), "--address", "x:1"]))


def test_unreachable_arm_pose_is_a_failed_record_not_an_abort() -> None:
    """A MuJoCo run whose camera pose the UR5 cannot reach is recorded as a failure."""
    from hybridvs.bench.plan import Chunk, RunSpec, config_hash
    from hybridvs.bench.suite import SuccessCriteria

    sc = load_scenario(
        SCEN / "paper_rotation.toml",
        ('backend="mujoco"', "task.initial.translation_m=[0.0, 0.0, 3.0]", "max_iterations=5"),
    )
    crit = SuccessCriteria()
    run = RunSpec(
        "t/far/jpc/mujoco/0",
        "t",
        "far",
        "far",
        None,
        "jpc",
        "mujoco",
        0,
        sc,
        PerceptionSpec(),
        crit,
        config_hash(sc, PerceptionSpec(), crit),
    )
    (rec,) = run_chunk(Chunk("c", (run,)))
    assert rec["stop_reason"].startswith("not run: camera pose unreachable")
    assert rec["success"] is False and rec["iterations"] == 0
