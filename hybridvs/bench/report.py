"""``report.md`` of a suite: law x metric tables, success rates with Wilson 95 % intervals,
sweep tables and figures (success rate, or iterations, against the swept value).

Medians of iterations and final errors are taken over the *successful* runs only (a failed run
has no meaningful convergence time); camera retreat and feature loss over all runs.
"""

from __future__ import annotations

import datetime as _dt
import subprocess
from collections import defaultdict
from pathlib import Path
from typing import Any

from hybridvs.bench.stats import median, wilson_interval
from hybridvs.bench.suite import Suite

Record = dict[str, Any]


def _fmt(x: float | None, scale: float = 1.0, digits: int = 3) -> str:
    """``x * scale`` to ``digits`` significant digits; ``0`` below 1e-3 (numerical zero)."""
    if x is None:
        return "–"
    v = x * scale
    return "0" if abs(v) < 1e-3 else f"{v:.{digits}g}"


def rate_cell(records: list[Record]) -> str:
    """``"k/n = p% [lo, hi]"`` with the Wilson interval."""
    n = len(records)
    k = sum(bool(r["success"]) for r in records)
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {100 * k / n:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}]" if n else "–"


def outcome_cell(rec: Record) -> str:
    """One run: ``✓ iterations`` or ``✗ stop reason`` (``✗ error`` when converged but outside
    the pose thresholds)."""
    if rec["success"]:
        return f"✓ {rec['iterations']}"
    return "✗ pose error" if rec["converged"] else f"✗ {rec['stop_reason']}"


def law_metric_table(records: list[Record], laws: list[str]) -> list[str]:
    """Markdown rows: one per law, aggregated over ``records``."""
    lines = [
        "| law | success (95% CI) | iterations* | final t err (mm)* | final R err (deg)* "
        "| final px RMS* | retreat (mm) | runs losing points |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for law in laws:
        rs = [r for r in records if r["law"] == law]
        if not rs:
            continue
        ok = [r for r in rs if r["success"]]
        lines.append(
            f"| {law} | {rate_cell(rs)} | {_fmt(median([r['iterations'] for r in ok]))} "
            f"| {_fmt(median([r['final_translation_error_m'] for r in ok]), 1e3)} "
            f"| {_fmt(median([r['final_rotation_error_deg'] for r in ok]))} "
            f"| {_fmt(median([r['final_pixel_rms'] for r in ok]))} "
            f"| {_fmt(median([r['camera_retreat_m'] for r in rs]), 1e3)} "
            f"| {sum(r['features_lost'] > 0 for r in rs)} |"
        )
    lines.append("")
    lines.append("\\* median over successful runs; retreat: median over all runs.")
    return lines


def _matrix(rows: list[str], laws: list[str], cell) -> list[str]:
    lines = ["| | " + " | ".join(laws) + " |", "|---" * (len(laws) + 1) + "|"]
    for row in rows:
        lines.append(f"| {row} | " + " | ".join(cell(row, law) for law in laws) + " |")
    return lines


def _git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            cwd=Path(__file__).parent,
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def sweep_figure(
    records: list[Record], laws: list[str], levels: list[float], label: str, path: Path
) -> bool:
    """Success rate (with Wilson bars) or, for one run per point, iterations against the swept
    value, one line per law. Returns False when matplotlib is missing."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return False
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    single = all(
        len([r for r in records if r["law"] == law and r["level"] == lv]) <= 1
        for law in laws
        for lv in levels
    )
    for law in laws:
        xs, ys, lo, hi = [], [], [], []
        for lv in levels:
            rs = [r for r in records if r["law"] == law and r["level"] == lv]
            if not rs:
                continue
            xs.append(lv)
            if single:
                ys.append(rs[0]["iterations"] if rs[0]["success"] else float("nan"))
            else:
                k = sum(bool(r["success"]) for r in rs)
                a, b = wilson_interval(k, len(rs))
                p = k / len(rs)
                ys.append(100 * p)
                lo.append(100 * max(0.0, p - a))
                hi.append(100 * max(0.0, b - p))
        if single:
            ax.plot(xs, ys, "o-", label=law)
        else:
            ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=law)
    ax.set_xlabel(label or "level")
    ax.set_ylabel("iterations to success (gap: failed)" if single else "success rate (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return True


def write_report(
    suite: Suite, records: list[Record], out_dir: Path, command: str | None = None
) -> Path:
    """Write ``out_dir/report.md`` (and ``out_dir/figures/*.png``); returns its path."""
    laws_all, skipped = suite.active_laws()
    present = {r["law"] for r in records}
    laws = [law for law in laws_all if law in present]
    laws += sorted(present - set(laws))
    sweep_labels = {c.group: c.label for c in suite.cases if c.group and c.label}
    sweep_labels.update({s.name: s.label for s in suite.sweeps})
    case_info = {c.name: c for c in suite.all_cases()}
    lines = [f"# Benchmark suite `{suite.name}`", ""]
    if suite.description:
        lines += [suite.description, ""]
    s = suite.success
    lines += [
        f"- Generated {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')} at commit "
        f"`{_git_commit()}` from `{suite.source}`.",
    ]
    if command:
        lines.append(f"- Command: `{command}`")
    lines += [
        f"- Success: {'converged (stop rule) and ' if s.require_converged else ''}final camera "
        f"pose error <= {1e3 * s.max_translation_error_m:g} mm and <= "
        f"{s.max_rotation_error_deg:g} deg. Intervals: Wilson score, 95 %.",
        f"- Runs: {len(records)}.",
    ]
    if skipped:
        lines.append(f"- Optional laws not registered (skipped): {', '.join(skipped)}.")
    lines.append("")
    by_backend: dict[str, list[Record]] = defaultdict(list)
    for r in records:
        by_backend[r["backend"]].append(r)
    for backend, recs in by_backend.items():
        lines += [f"## Backend `{backend}`", "", "### All runs", ""]
        lines += law_metric_table(recs, laws)
        lines.append("")
        groups: dict[str, list[Record]] = defaultdict(list)
        for r in recs:
            groups[r["group"]].append(r)
        fixed_cases = []
        for group, grs in groups.items():
            levels = sorted({r["level"] for r in grs if r["level"] is not None})
            if levels:
                glaws = [law for law in laws if any(r["law"] == law for r in grs)]
                desc = case_info[grs[0]["case"]].description
                lines += [f"### Sweep `{group}`", ""]
                if desc:
                    lines += [desc, ""]
                label = sweep_labels.get(group, "") or "level"
                single = all(
                    len([r for r in grs if r["law"] == law and r["level"] == lv]) <= 1
                    for law in glaws
                    for lv in levels
                )

                def cell(row, law, grs=grs, single=single):
                    rs = [r for r in grs if r["law"] == law and f"{r['level']:g}" == row]
                    if not rs:
                        return "–"
                    return outcome_cell(rs[0]) if single else rate_cell(rs)

                rows = [f"{lv:g}" for lv in levels]
                lines += [
                    f"Success against {label}"
                    + (" (✓ iterations, or ✗ stop reason):" if single else " (k/n, Wilson 95 %):"),
                    "",
                ]
                lines += _matrix(rows, glaws, cell)

                def err_cell(row, law, grs=grs):
                    ok = [
                        r
                        for r in grs
                        if r["law"] == law and f"{r['level']:g}" == row and r["success"]
                    ]
                    return _fmt(median([r["final_translation_error_m"] for r in ok]), 1e3)

                lines += ["", "Median final translation error of the successful runs (mm):", ""]
                lines += _matrix(rows, glaws, err_cell)
                fig = Path("figures") / f"{group}_{backend}.png"
                if sweep_figure(grs, glaws, levels, label, out_dir / fig):
                    lines += ["", f"![{group}]({fig.as_posix()})"]
                lines.append("")
            elif all(len([r for r in grs if r["law"] == law]) <= 1 for law in laws):
                fixed_cases.append(group)
            else:
                c = case_info[grs[0]["case"]]
                lines += [f"### Case `{group}`", ""]
                if c.description:
                    lines += [c.description, ""]
                if c.random is not None:
                    r = c.random
                    lines += [
                        f"{r.n} random initial poses (seed {r.seed}): rotation angle uniform in "
                        f"[0, {r.max_rotation_deg:g}] deg about a uniform axis, translation "
                        f"uniform in a ball of radius {1e3 * r.max_translation_m:g} mm, every "
                        "point in view.",
                        "",
                    ]
                    one_law = [x for x in grs if x["law"] == grs[0]["law"]]
                    rot = [x["initial_rotation_deg"] for x in one_law]
                    tr = [x["initial_translation_m"] for x in one_law]
                    lines += [
                        f"Drawn (after rejection): rotation median {_fmt(median(rot))} deg, "
                        f"max {_fmt(max(rot))} deg; translation median "
                        f"{_fmt(median(tr), 1e3)} mm, max {_fmt(max(tr), 1e3)} mm.",
                        "",
                    ]
                lines += law_metric_table(grs, laws)
                lines.append("")
        if fixed_cases:
            flaws = [
                law for law in laws if any(r["law"] == law for g in fixed_cases for r in groups[g])
            ]

            def get(row, law, groups=groups):
                rs = [r for r in groups[row] if r["law"] == law]
                return rs[0] if rs else None

            lines += ["### Fixed cases", ""]
            for g in fixed_cases:
                d = case_info[groups[g][0]["case"]].description
                if d:
                    lines.append(f"- `{g}`: {d}")
            lines += ["", "Outcome (✓ iterations, or ✗ stop reason):", ""]
            lines += _matrix(
                fixed_cases,
                flaws,
                lambda row, law: outcome_cell(get(row, law)) if get(row, law) else "–",
            )
            lines += ["", "Camera retreat (mm):", ""]
            lines += _matrix(
                fixed_cases,
                flaws,
                lambda row, law: (
                    _fmt(get(row, law)["camera_retreat_m"], 1e3) if get(row, law) else "–"
                ),
            )
            lines += [
                "",
                "Smallest distance of a point to the image border over the run (px; "
                "negative: it left the image):",
                "",
            ]
            lines += _matrix(
                fixed_cases,
                flaws,
                lambda row, law: (
                    _fmt(get(row, law)["min_border_margin_px"]) if get(row, law) else "–"
                ),
            )
            lines += ["", "Final camera pose error (mm / deg):", ""]
            lines += _matrix(
                fixed_cases,
                flaws,
                lambda row, law: (
                    (
                        f"{1e3 * get(row, law)['final_translation_error_m']:.3g} / "
                        f"{get(row, law)['final_rotation_error_deg']:.3g}"
                    )
                    if get(row, law)
                    else "–"
                ),
            )
            lines.append("")
    path = out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
