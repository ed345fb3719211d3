"""Command-line interface: ``hybridvs run | view | laws | bench``.

Every error the package raises on purpose is printed as one line, ``hybridvs: error: ...``, and
the process exits with status 2 without writing anything.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from hybridvs import __version__
from hybridvs.config import LawConfig, Scenario, load_scenario
from hybridvs.errors import HybridVSError, ScenarioError

EXIT_USAGE = 2


def _law_options_text() -> str:
    """Human-readable list of the laws, then each option table once with its defaults."""
    from hybridvs.laws import registry

    lines = ["laws:"]
    tables: dict[str, list[str]] = {}
    for name in registry.names():
        spec = registry.get(name)
        kind = "model-free" if spec.model_free else "model-based"
        if spec.family == "ibvs":
            kind = "image only"
        lines.append(f"  {name:8s} {spec.summary} ({kind}, >= {spec.min_points} points)")
        tables.setdefault(spec.options, []).append(name)
    law_fields = {f.name: f for f in dataclasses.fields(LawConfig)}
    for table, names in tables.items():
        lines.append(f"options [law.{table}] (used by {', '.join(names)}):")
        opts = law_fields[table].default_factory()
        for f in dataclasses.fields(opts):
            value = getattr(opts, f.name)
            if dataclasses.is_dataclass(value):
                for g in dataclasses.fields(value):
                    key = f"law.{table}.{f.name}.{g.name}"
                    lines.append(f"  {key} = {getattr(value, g.name)!r}")
            else:
                lines.append(f"  law.{table}.{f.name} = {value!r}")
    lines.append(
        "options of every law: law.gain.{type,value,a,b,c,at_zero,at_infinity,slope_at_zero}, "
        "law.saturation.{max_linear_m_s,max_angular_rad_s}, law.pinv.{threshold,damping}"
    )
    return "\n".join(lines)


def cmd_laws(args: argparse.Namespace) -> int:
    """``hybridvs laws``: list the registered laws and their options."""
    print(_law_options_text())
    return 0


def resolve_scenario(args: argparse.Namespace) -> Scenario:
    """Load the scenario file with ``--backend``, ``--law`` and ``--set`` applied."""
    overrides = list(args.set or [])
    if args.backend:
        overrides.append(f"backend={json.dumps(args.backend)}")
    if args.law:
        overrides.append(f"law.name={json.dumps(args.law)}")
    try:
        return load_scenario(args.scenario, tuple(overrides))
    except ScenarioError as err:
        raise ScenarioError(
            "", f"{args.scenario}: {err.field + ': ' if err.field else ''}{err.message}"
        ) from None


def cmd_run(args: argparse.Namespace) -> int:
    """``hybridvs run SCENARIO``: run one scenario and write its outputs."""
    from hybridvs.metrics import summary
    from hybridvs.outputs import available_dir, check_out_dir, write_run
    from hybridvs.runner import run_scenario
    from hybridvs.viz.callbacks import chain_callbacks
    from hybridvs.viz.progress import Progress
    from hybridvs.viz.rerun_log import make_logger

    scenario = resolve_scenario(args)
    if args.out is not None:
        out = Path(args.out)
        check_out_dir(out)
    else:
        out = available_dir(Path("runs"), f"{scenario.name}-{scenario.law.name}-{scenario.backend}")
    logger = make_logger(scenario, args.viewer, out)
    bar = None if args.quiet else Progress(scenario.max_iterations, scenario.name)
    try:
        result = run_scenario(
            scenario, chain_callbacks(logger and logger.on_iteration, bar and bar.on_iteration)
        )
        if bar is not None:
            bar.close()
        summ = summary(result)
        writers = [] if logger is None else [logger.write_into]
        if not args.no_figures:
            from hybridvs.viz.figures import write_figures

            writers.append(lambda d: write_figures(result, scenario, d))
        write_run(out, scenario, result, summ, extra_writers=tuple(writers))
        if logger is not None and args.viewer == "serve":
            logger.keep_serving()  # the logger printed its address; blocks until Ctrl-C
    finally:
        if bar is not None:
            bar.close()
        if logger is not None:
            logger.close()
    if not args.quiet:
        print(
            f"{scenario.name} [{scenario.law.name}, {scenario.backend}]: {summ['stop_reason']} "
            f"after {summ['iterations']} iterations; pixel RMS {summ['final_pixel_rms']:.3g} px, "
            f"pose error {1000 * summ['final_translation_error_m']:.3g} mm / "
            f"{summ['final_rotation_error_deg']:.3g} deg, retreat "
            f"{1000 * summ['camera_retreat_m']:.3g} mm"
        )
        print(f"outputs: {out}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    """``hybridvs view RUN_DIR``: open ``RUN_DIR/recording.rrd`` in the native viewer."""
    from hybridvs.viz.rerun_log import view_run

    view_run(args.run_dir, wait=True)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``hybridvs``."""
    p = argparse.ArgumentParser(prog="hybridvs", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"hybridvs {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario and write its outputs")
    run.add_argument("scenario", help="scenario TOML file (see scenarios/)")
    run.add_argument("--backend", choices=["ideal", "mujoco"], help="override scenario backend")
    run.add_argument("--law", help="override law.name (see `hybridvs laws`)")
    run.add_argument(
        "--out",
        help="output directory (must not exist or be empty); "
        "default runs/<scenario>-<law>-<backend>[-N]",
    )
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY.PATH=VALUE",
        help="override a scenario field, value in TOML syntax (repeatable)",
    )
    run.add_argument(
        "--viewer",
        choices=["save", "spawn", "serve", "none"],
        default="save",
        help="rerun sink: save recording.rrd in the run directory (default), spawn the native "
        "viewer, serve the web viewer on localhost, or none",
    )
    run.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    run.add_argument("--quiet", action="store_true", help="print nothing on success")
    run.set_defaults(func=cmd_run)
    view = sub.add_parser("view", help="open a saved run's recording in the rerun viewer")
    view.add_argument("run_dir", help="a run directory holding recording.rrd")
    view.set_defaults(func=cmd_view)
    laws = sub.add_parser("laws", help="list the control laws and their options")
    laws.set_defaults(func=cmd_laws)
    from hybridvs.bench.cli import add_bench_parser

    add_bench_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hybridvs`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except HybridVSError as err:
        print(f"hybridvs: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(
            "hybridvs: interrupted; finished results are kept (bench: re-run to resume)",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    sys.exit(main())
