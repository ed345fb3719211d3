"""Suite files: a TOML description of a benchmark, loaded into typed, validated dataclasses.

A suite names a base scenario file, the laws and backends to run, the success thresholds and
its cases. Every case is a base scenario modified by ``--set`` style overrides (``set``), an
initial / desired pose, optionally random initial poses (``random``) and the perception model
(keys ``perception.*`` in ``set``, see :class:`~hybridvs.bench.perception.PerceptionSpec`). A
``[[sweeps]]`` entry expands into one case per value, ``{value}`` in its ``set`` strings being
replaced by the value (cases named ``<sweep>=<value>``, grouped as ``<sweep>`` in the report).

Loading goes through :func:`hybridvs.dataload.from_dict`, so an unknown key or a wrong type is a
:class:`~hybridvs.errors.ScenarioError` naming the dotted field, e.g. ``cases[2].random.n``;
law names are checked against the registry here, before anything runs.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from hybridvs.config import PoseSpec
from hybridvs.dataload import from_dict, require_positive
from hybridvs.errors import ScenarioError

BackendName = Literal["ideal", "mujoco"]

#: Where suites named without a path are looked up (cwd first, then the repository).
SUITE_DIRS: tuple[Path, ...] = (
    Path("scenarios/suites"),
    Path(__file__).resolve().parents[2] / "scenarios" / "suites",
)


@dataclass(frozen=True)
class SuccessCriteria:
    """When a run counts as a success: it converged (stop rule held) *and* its final camera pose
    error is within ``|p_final - p*| <= max_translation_error_m`` and
    ``angle(cd_R_c) <= max_rotation_error_deg``."""

    max_translation_error_m: float = 0.005
    max_rotation_error_deg: float = 0.5
    require_converged: bool = True

    def validate(self) -> None:
        require_positive(self, "max_translation_error_m", "max_rotation_error_deg")

    def is_success(self, metrics: dict[str, Any]) -> bool:
        """Apply the criteria to :func:`hybridvs.metrics.task_metrics` output."""
        if self.require_converged and not metrics["converged"]:
            return False
        t, r = metrics["final_translation_error_m"], metrics["final_rotation_error_deg"]
        return bool(
            math.isfinite(t)
            and math.isfinite(r)
            and t <= self.max_translation_error_m
            and r <= self.max_rotation_error_deg
        )


@dataclass(frozen=True)
class RandomPoses:
    """``n`` random initial poses around the desired one (:mod:`hybridvs.tasks`): translation
    uniform in a ball of radius ``max_translation_m``, rotation of uniform axis and angle uniform
    in ``[0, max_rotation_deg]``, every target point in view; run ``i`` uses seed ``seed + i``
    (for the pose draw of the whole set and for the run's pixel noise)."""

    n: int
    seed: int = 0
    max_rotation_deg: float = 45.0
    max_translation_m: float = 0.15

    def validate(self) -> None:
        if self.n < 1:
            raise ScenarioError("n", f"must be >= 1, got {self.n}")
        if self.seed < 0:
            raise ScenarioError("seed", f"must be >= 0, got {self.seed}")
        if not 0 <= self.max_rotation_deg <= 180:
            raise ScenarioError("max_rotation_deg", "must be in [0, 180]")
        if not self.max_translation_m >= 0:
            raise ScenarioError("max_translation_m", "must be >= 0")


@dataclass(frozen=True)
class Case:
    """One benchmark case.

    Attributes:
        name: Unique case name (part of the run id).
        scenario: Base scenario file, relative to the suite file (default: the suite's).
        initial, desired: Replace ``task.initial`` / ``task.desired`` of the base scenario.
        set: Overrides ``key.path=value`` (TOML value); ``perception.*`` keys set the
            perception model, every other key the scenario.
        laws: Run only these laws (default: the suite's laws).
        random: Random initial poses instead of the fixed one.
        group: Report group (default: the case name).
        level: The swept value (reported on the x axis of its group).
        description: One line for the report.
        label: Axis label of the level in the report, with its unit (cases of one group set
            the same level axis by hand, e.g. when another setting must follow the level).
    """

    name: str
    scenario: str | None = None
    initial: PoseSpec | None = None
    desired: PoseSpec | None = None
    set: tuple[str, ...] = ()
    laws: tuple[str, ...] | None = None
    random: RandomPoses | None = None
    group: str = ""
    level: float | None = None
    description: str = ""
    label: str = ""

    def validate(self) -> None:
        if not self.name or "/" in self.name:
            raise ScenarioError("name", f"must be non-empty without '/', got {self.name!r}")


@dataclass(frozen=True)
class Sweep:
    """A parameter sweep: one case ``<name>=<value>`` per value, ``{value}`` substituted in
    ``set`` (as a TOML integer when the value is integral, else a float; other fields as in
    :class:`Case`)."""

    name: str
    values: tuple[float, ...]
    set: tuple[str, ...]
    scenario: str | None = None
    initial: PoseSpec | None = None
    desired: PoseSpec | None = None
    laws: tuple[str, ...] | None = None
    random: RandomPoses | None = None
    description: str = ""
    #: Axis label of the swept value in the report, with its unit.
    label: str = ""

    def validate(self) -> None:
        if not self.values:
            raise ScenarioError("values", "give at least one value")
        if not any("{value}" in s for s in self.set):
            raise ScenarioError("set", "no entry contains {value}; the sweep would change nothing")

    def cases(self) -> list[Case]:
        """The cases of this sweep, in value order."""
        return [
            Case(
                name=f"{self.name}={v:g}",
                scenario=self.scenario,
                initial=self.initial,
                desired=self.desired,
                set=tuple(s.replace("{value}", _toml_number(v)) for s in self.set),
                laws=self.laws,
                random=self.random,
                group=self.name,
                level=float(v),
                description=self.description,
            )
            for v in self.values
        ]


@dataclass(frozen=True)
class Suite:
    """A benchmark suite (see the module docstring).

    Attributes:
        name: Suite name (part of every run id).
        scenario: Default base scenario file, relative to the suite file.
        laws: Laws to run; each must be registered.
        optional_laws: Laws run only when registered (e.g. model-free ones being written);
            the report lists the ones skipped.
        backends: Backends to run (``--backend`` picks one of them).
        set: Overrides applied to every case before the case's own.
        batch_size: Runs of one case and law on the ideal backend grouped into one numpy batch
            (1: every run alone). MuJoCo runs are never batched.
        success: Success thresholds.
        cases, sweeps: The cases.
        source: The suite file (set by :func:`load_suite`).
    """

    name: str
    laws: tuple[str, ...]
    description: str = ""
    scenario: str | None = None
    optional_laws: tuple[str, ...] = ()
    backends: tuple[BackendName, ...] = ("ideal",)
    set: tuple[str, ...] = ()
    batch_size: int = 16
    success: SuccessCriteria = field(default_factory=SuccessCriteria)
    cases: tuple[Case, ...] = ()
    sweeps: tuple[Sweep, ...] = ()
    source: str = ""

    def validate(self) -> None:
        if not self.laws:
            raise ScenarioError("laws", "give at least one law")
        for i, name in enumerate(self.laws):
            _check_law(name, f"laws[{i}]")
        if not self.backends:
            raise ScenarioError("backends", "give at least one backend")
        if self.batch_size < 1:
            raise ScenarioError("batch_size", f"must be >= 1, got {self.batch_size}")
        if not self.cases and not self.sweeps:
            raise ScenarioError("cases", "the suite has no [[cases]] and no [[sweeps]]")
        seen: set[str] = set()
        for where, case in self._located_cases():
            if case.name in seen:
                raise ScenarioError(f"{where}.name", f"duplicate case name {case.name!r}")
            seen.add(case.name)
            for j, name in enumerate(case.laws or ()):
                _check_law(name, f"{where}.laws[{j}]")
            if case.scenario is None and self.scenario is None:
                raise ScenarioError(
                    f"{where}.scenario", "no scenario file here and no suite-level scenario"
                )

    def _located_cases(self) -> list[tuple[str, Case]]:
        out = [(f"cases[{i}]", c) for i, c in enumerate(self.cases)]
        for i, s in enumerate(self.sweeps):
            out += [(f"sweeps[{i}]", c) for c in s.cases()]
        return out

    def all_cases(self) -> list[Case]:
        """Explicit cases then the sweeps' cases, in file order."""
        return [c for _, c in self._located_cases()]

    def located_cases(self) -> list[tuple[str, Case]]:
        """``(field path, case)`` pairs, for error messages."""
        return self._located_cases()

    def active_laws(self) -> tuple[list[str], list[str]]:
        """``(laws to run, optional laws skipped because they are not registered)``."""
        from hybridvs.laws import registry

        known = set(registry.names())
        laws = list(self.laws)
        skipped = []
        for name in self.optional_laws:
            if name in known:
                if name not in laws:
                    laws.append(name)
            else:
                skipped.append(name)
        return laws, skipped

    def base_dir(self) -> Path:
        """Directory against which relative scenario paths are resolved."""
        return Path(self.source).parent if self.source else Path.cwd()


def _toml_number(v: float) -> str:
    """``v`` in TOML syntax: an integer when integral (so it also fits integer fields)."""
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def _check_law(name: str, where: str) -> None:
    from hybridvs.errors import UnknownLawError
    from hybridvs.laws import registry

    try:
        registry.get(name)
    except UnknownLawError as err:
        raise ScenarioError(where, err.message) from None


def resolve_suite_path(suite: str | Path) -> Path:
    """A suite given as a path, or as a name looked up in :data:`SUITE_DIRS`.

    Raises:
        ScenarioError: no such file, with the suites that exist.
    """
    p = Path(suite)
    if p.suffix == ".toml" or p.exists() or len(p.parts) > 1:
        if not p.is_file():
            raise ScenarioError("", f"suite file {str(p)!r} does not exist")
        return p
    for d in SUITE_DIRS:
        cand = d / f"{suite}.toml"
        if cand.is_file():
            return cand
    known = sorted({q.stem for d in SUITE_DIRS if d.is_dir() for q in d.glob("*.toml")})
    raise ScenarioError("", f"unknown suite {str(suite)!r}; known suites: {', '.join(known)}")


def load_suite_dict(data: dict[str, Any], source: str = "") -> Suite:
    """Validate a parsed suite table (``source``: the file, for relative paths)."""
    data = dict(data)
    if "source" in data:
        raise ScenarioError("source", "is set by the loader, do not give it")
    suite = from_dict(Suite, data)
    return replace(suite, source=source)


def load_suite(suite: str | Path) -> Suite:
    """Read and validate a suite file (a path or a name in ``scenarios/suites/``).

    Raises:
        ScenarioError: missing file, invalid TOML, or any invalid field; the message starts
            with the file name and names the field.
    """
    path = resolve_suite_path(suite)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError("", f"{path}: not valid TOML ({err})") from None
    data.setdefault("name", path.stem)
    try:
        return load_suite_dict(data, str(path))
    except ScenarioError as err:
        raise ScenarioError(
            "", f"{path}: {err.field + ': ' if err.field else ''}{err.message}"
        ) from None
