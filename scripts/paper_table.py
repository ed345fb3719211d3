"""Print the README's results table: every law on the two paper tasks.

Usage: python scripts/paper_table.py [--backend ideal|mujoco] [--laws ibvs,pbvs,...]
"""

from __future__ import annotations

import argparse

from hybridvs.config import load_scenario
from hybridvs.laws import registry
from hybridvs.metrics import summary
from hybridvs.runner import run_scenario

TASKS = ("scenarios/paper_rotation.toml", "scenarios/paper_general.toml")
VARIANTS = {
    "ibvs": ('law.name="ibvs"',),
    "ibvs-mean": ('law.name="ibvs"', 'law.ibvs.interaction="mean"'),
    "pbvs": ('law.name="pbvs"',),
}


def fmt(v, scale=1.0, digits=1):
    return "n/a" if v is None else f"{v * scale:.{digits}f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backend", default="ideal")
    p.add_argument("--laws", default=",".join(["ibvs", "ibvs-mean", *registry.names()[1:]]))
    args = p.parse_args()
    for task in TASKS:
        print(f"\n{task} ({args.backend})\n")
        print(
            "| law | converged | iterations | retreat (mm) | max abs vz (mm/s) | path ratio "
            "| max path dev. (mm) | min border margin (px) | features lost "
            "| max excursion (px) | final error (mm / deg) |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for law in args.laws.split(","):
            over = VARIANTS.get(law, (f'law.name="{law}"',))
            sc = load_scenario(task, (*over, f'backend="{args.backend}"'))
            s = summary(run_scenario(sc))
            print(
                f"| {law} | {s['converged']} | {s['iterations']} "
                f"| {fmt(s['camera_retreat_m'], 1e3)} | {fmt(s['max_abs_vz_m_s'], 1e3)} "
                f"| {fmt(s['path_length_ratio'], 1, 3)} "
                f"| {fmt(s['max_path_deviation_m'], 1e3)} | {fmt(s['min_border_margin_px'])} "
                f"| {s['features_lost']} | {fmt(s['max_feature_excursion_px'])} "
                f"| {fmt(s['final_translation_error_m'], 1e3, 3)} / "
                f"{fmt(s['final_rotation_error_deg'], 1, 3)} |"
            )


if __name__ == "__main__":
    main()
