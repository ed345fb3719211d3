"""Expansion of a suite into runs with stable ids, grouped into deterministic chunks.

A run is one law on one backend from one initial pose, identified by
``run_id = "<suite>/<case>/<law>/<backend>/<seed>"`` and fingerprinted by ``config_hash``, the
SHA-256 (first 16 hex digits) of its resolved scenario, perception model and success criteria:
a stored result is reused only when both match, so editing a case re-runs exactly that case.

Runs of one case, law and backend are cut, in seed order, into chunks of ``batch_size`` runs on
the ideal backend (one numpy batch, :func:`hybridvs.runner.run_scenarios`) and of one run on any
other backend. The chunks depend only on the suite, never on the executor, the number of jobs
or on which results already exist: a resumed chunk is re-run whole (and only its missing
records are written), so every result is the one an uninterrupted run gives.
"""

from __future__ import annotations

import copy
import hashlib
import json
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from hybridvs.bench.perception import PerceptionSpec
from hybridvs.bench.suite import Case, SuccessCriteria, Suite
from hybridvs.config import Scenario, load_scenario_dict, parse_override, set_path
from hybridvs.dataload import from_dict, to_dict
from hybridvs.errors import HybridVSError, ScenarioError
from hybridvs.tasks import random_scenarios


@dataclass(frozen=True)
class RunSpec:
    """One planned run (everything a worker needs; picklable)."""

    run_id: str
    suite: str
    case: str
    group: str
    level: float | None
    law: str
    backend: str
    seed: int
    scenario: Scenario
    perception: PerceptionSpec
    success: SuccessCriteria
    config_hash: str


@dataclass(frozen=True)
class Chunk:
    """Runs executed together (one batch); ``chunk_id`` is stable."""

    chunk_id: str
    runs: tuple[RunSpec, ...]


def config_hash(scenario: Scenario, perception: PerceptionSpec, success: SuccessCriteria) -> str:
    """Fingerprint of what determines a run's result (see the module docstring)."""
    doc = {
        "scenario": to_dict(scenario),
        "perception": to_dict(perception),
        "success": to_dict(success),
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _read_toml(path: Path, where: str) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except OSError as err:
        raise ScenarioError(
            where, f"cannot read scenario file {str(path)!r}: {err.strerror}"
        ) from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(where, f"{path}: not valid TOML ({err})") from None


def case_scenario(suite: Suite, case: Case, where: str) -> tuple[Scenario, PerceptionSpec]:
    """The validated scenario (law not yet set) and perception model of ``case``.

    Raises:
        ScenarioError: naming ``where`` (the case's field path) and the offending key.
    """
    rel = case.scenario or suite.scenario
    path = (suite.base_dir() / rel) if rel else None
    if path is None:
        raise ScenarioError(f"{where}.scenario", "no scenario file")
    doc = copy.deepcopy(_read_toml(path, f"{where}.scenario"))
    doc.setdefault("name", path.stem)
    doc["name"] = case.name
    for which in ("initial", "desired"):
        pose = getattr(case, which)
        if pose is not None:
            doc.setdefault("task", {})[which] = to_dict(pose)
    doc["perception"] = {}
    for label, entries in (("set", suite.set), (f"{where}.set", case.set)):
        for i, text in enumerate(entries):
            try:
                key, value = parse_override(text)
                set_path(doc, key, value)
            except ScenarioError as err:
                raise ScenarioError(f"{label}[{i}]", err.message) from None
    perception_doc = doc.pop("perception")
    try:
        perception = from_dict(PerceptionSpec, perception_doc, "perception")
        scenario = load_scenario_dict(doc)
    except ScenarioError as err:
        raise ScenarioError(f"{where}: {err.field}" if err.field else where, err.message) from None
    return scenario, perception


def _case_tasks(case: Case, scenario: Scenario, where: str) -> list[Scenario]:
    if case.random is None:
        return [scenario]
    r = case.random
    try:
        return random_scenarios(
            scenario,
            r.n,
            r.seed,
            max_rotation_deg=r.max_rotation_deg,
            max_translation_m=r.max_translation_m,
        )
    except HybridVSError as err:
        raise ScenarioError(f"{where}.random", str(err)) from None


def plan_suite(suite: Suite, backends: tuple[str, ...] | None = None) -> list[Chunk]:
    """Every chunk of ``suite`` on ``backends`` (default: the suite's), all scenarios validated.

    Raises:
        ScenarioError: a backend the suite does not list, or any invalid case (before any run).
    """
    chosen = tuple(backends) if backends else suite.backends
    for b in chosen:
        if b not in ("ideal", "mujoco"):
            raise ScenarioError("--backend", f"unknown backend {b!r}; use ideal or mujoco")
    laws, _ = suite.active_laws()
    chunks: list[Chunk] = []
    for where, case in suite.located_cases():
        scenario, perception = case_scenario(suite, case, where)
        case_laws = list(case.laws) if case.laws else laws
        for backend in chosen:
            base = replace(scenario, backend=backend)
            tasks = _case_tasks(case, base, where)
            for law in case_laws:
                try:
                    law_cfg = base.with_law(law).law  # validates the law against the case
                except ScenarioError as err:
                    raise ScenarioError(f"{where}: law {law}: {err.field}", err.message) from None
                # Tasks differ from the validated base only by poses the sampler keeps in view.
                runs_sc = [replace(t, law=law_cfg) for t in tasks]
                specs = [
                    RunSpec(
                        run_id=f"{suite.name}/{case.name}/{law}/{backend}/{sc.seed}",
                        suite=suite.name,
                        case=case.name,
                        group=case.group or case.name,
                        level=case.level,
                        law=law,
                        backend=backend,
                        seed=sc.seed,
                        scenario=sc,
                        perception=perception,
                        success=suite.success,
                        config_hash=config_hash(sc, perception, suite.success),
                    )
                    for sc in runs_sc
                ]
                size = suite.batch_size if backend == "ideal" else 1
                for start in range(0, len(specs), size):
                    part = tuple(specs[start : start + size])
                    chunks.append(Chunk(f"{part[0].run_id}+{len(part)}", part))
    ids = [r.run_id for c in chunks for r in c.runs]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise ScenarioError("cases", f"two runs share the id {dup!r}; give distinct seeds")
    return chunks
