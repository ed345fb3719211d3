"""Model-free estimation accuracy against the ground truth, with and without faults.

Usage: python scripts/modelfree_accuracy.py [--law jpc-mf]

Runs both paper tasks on both backends, clean and with faults (pixel noise, odometry noise and
bias, scale-prior error), and prints the c0_T_c and c0_T_cd errors (median / max over the run,
and final) with the servo outcome.
"""

from __future__ import annotations

import argparse

from hybridvs.config import load_scenario
from hybridvs.metrics import summary
from hybridvs.runner import run_scenario

TASKS = ("scenarios/paper_rotation.toml", "scenarios/paper_general.toml")
FAULTS = {
    "clean": (),
    "pixel 0.5 px": ("noise.pixel_std_px=0.5", "stop.threshold=1.0"),
    "odometry 5 mm/s + 5 mrad/s": (
        "model_free.odometry_linear_std_m_s=0.005",
        "model_free.odometry_angular_std_rad_s=0.005",
    ),
    "odometry bias 2 mm/s": ("model_free.odometry_linear_bias_m_s=[0.002, 0.0, 0.0]",),
    "scale prior +5 %": ("model_free.scale_prior_rel_error=0.05",),
}


def fmt(d: dict | None, key: str) -> str:
    v = None if d is None else d.get(key)
    return "n/a" if v is None else f"{v:.2f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--law", default="jpc-mf")
    p.add_argument("--backends", default="ideal,mujoco")
    args = p.parse_args()
    print(
        "| task | backend | faults | converged | iterations | final pixel RMS (px) "
        "| c0_T_c err median / max (mm) | max (deg) | c0_T_cd err max -> final (mm) "
        "| final pose error (mm / deg) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for task in TASKS:
        for backend in args.backends.split(","):
            for label, over in FAULTS.items():
                if backend == "mujoco" and label.startswith("pixel"):
                    continue  # the arm's pixels come from rendered images
                sc = load_scenario(task, (f'law.name="{args.law}"', f'backend="{backend}"', *over))
                s = summary(run_scenario(sc))
                est = s["estimation"]
                c, g = est["mf_err_mm"], est["mf_goal_err_mm"]
                print(
                    f"| {sc.name} | {backend} | {label} | {s['converged']} | {s['iterations']} "
                    f"| {s['final_pixel_rms']:.2f} | {fmt(c, 'median')} / {fmt(c, 'max')} "
                    f"| {fmt(est['mf_err_deg'], 'max')} "
                    f"| {fmt(g, 'max')} -> {fmt(g, 'final')} "
                    f"| {1e3 * s['final_translation_error_m']:.2f} / "
                    f"{s['final_rotation_error_deg']:.3f} |"
                )


if __name__ == "__main__":
    main()
