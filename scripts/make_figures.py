"""Regenerate the README figures of the two paper tasks into ``docs/figures/``.

Runs ``scenarios/paper_rotation.toml`` and ``scenarios/paper_general.toml`` with each of the laws
ibvs, pbvs, 2.5d, jpc and pmjc on the ideal backend and writes one comparison figure per task
(one row per law: image trajectories, camera velocity, 3-D camera path), as the paper's
Figs. 2-5::

    python scripts/make_figures.py [--out docs/figures] [--dpi 80]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from hybridvs.config import load_scenario
from hybridvs.runner import RunResult, run_scenario
from hybridvs.viz.figures import comparison_figure
from hybridvs.viz.progress import Progress

ROOT = Path(__file__).resolve().parent.parent
LAWS = ("ibvs", "pbvs", "2.5d", "jpc", "pmjc", "jpc-mf")
TASKS = {
    "paper_rotation": "Task 1: pi/4 rotation about the optical axis",
    "paper_general": "Task 2: general motion (rotation and translation)",
}


def run_task(scenario_path: Path, laws: tuple[str, ...] = LAWS) -> dict[str, RunResult]:
    """Run one scenario file with each law on the ideal backend.

    Args:
        scenario_path: The scenario TOML file.
        laws: Law names (``law.name``).

    Returns:
        The runs keyed by law name.
    """
    results = {}
    for law in laws:
        scenario = load_scenario(scenario_path, (f"law.name={json.dumps(law)}", 'backend="ideal"'))
        with Progress(scenario.max_iterations, f"{scenario.name} {law:5s}") as bar:
            results[law] = run_scenario(scenario, on_iteration=bar.on_iteration)
    return results


def main(argv: list[str] | None = None) -> int:
    """Write ``<task>_comparison.png`` for each paper task; print where."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    p.add_argument("--dpi", type=int, default=80)
    args = p.parse_args(argv)
    for name, title in TASKS.items():
        results = run_task(ROOT / "scenarios" / f"{name}.toml")
        path = comparison_figure(results, title, args.out / f"{name}_comparison.png", dpi=args.dpi)
        stops = ", ".join(
            f"{law}: {r.stop_reason[0]} ({int(r.iterations[0])} it.)" for law, r in results.items()
        )
        print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}  [{stops}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
