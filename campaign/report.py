"""A campaign's report: PNG figures and a markdown summary beside them, from its journal.

What a researcher asks of a Monte Carlo campaign, one figure each:
- how the controllers compare over all draws: CDFs of the path error and of the recovery time;
- on the same draw (paired, same noise): the per-draw difference LADRC - PID;
- which inputs matter: Spearman rank correlation of each input with the metric, per controller
  (rank, so that a monotone but non-linear effect counts in full);
- which (wc, w0) is robust: the 95th percentile of the metric over the draws at each point of
  the gain grid;
- how often runs fail (not flown to the end, or never back within the band after the
  disturbance), with Wilson 95 % intervals;
- whether N draws are enough: the 95th percentile over the first n draws against n, with its
  distribution-free 95 % interval from order statistics and the coverage it really has
  (campaign/intervals.py), none below the 59 draws such an interval takes.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import numpy as np
from scipy import stats

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first

from campaign.intervals import fewest_runs, quantile_interval, quantile_lower_bound, wilson
from campaign.outputs import CampaignDir

COLOURS = {"ladrc": "tab:blue", "pid": "tab:orange"}
UNITS = {"path": "m", "rms": "m|rad", "max": "m|rad", "iae": "m s|rad s"}


class ReportError(RuntimeError):
    """A journal a report cannot be made of (nothing flown yet)."""


def _figure(*args, **kwargs):
    return plt.subplots(*args, **kwargs)


def _save(fig, path: Path, description: str = "") -> Path:
    """The figure as a PNG; ``description``, what it states in numbers, also in its metadata."""
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Description": description} if description else None)
    plt.close(fig)
    return path


def failed(result: dict) -> bool:
    """A run that failed: not flown to the end, or never back within the 5 cm band after its
    disturbance (never settled, when it had none)."""
    if result.get("status") != "ok":
        return True
    m = result.get("metrics") or {}
    key = "recovery_path" if m.get("event_t") is not None else "settle_path"
    return m.get(key) is None


def _metric(results: list[dict], name: str) -> np.ndarray:
    return np.array(
        [np.nan if (v := (r.get("metrics") or {}).get(name)) is None else float(v) for r in results]
    )


def make_report(folder: CampaignDir, metric: str = "path_rms") -> list[Path]:
    """Write the figures and ``summary.md`` into ``folder.report``; the paths written."""
    results = sorted(folder.results().values(), key=lambda r: r["run"])
    if not results:
        raise ReportError(f"{folder.journal}: no run has landed yet")
    out = folder.report
    out.mkdir(parents=True, exist_ok=True)
    controllers = sorted({r["controller"] for r in results})
    ok = [r for r in results if r.get("status") == "ok"]
    by_ctrl = {c: [r for r in ok if r["controller"] == c] for c in controllers}
    files: list[Path] = []
    lines = [f"# Campaign {folder.path.name}", ""]
    lines += _overview(results, controllers)
    files.append(_cdfs(by_ctrl, out))
    paired, text = _paired(ok, controllers, metric, out)
    lines += text
    if paired:
        files.append(paired)
    sens, text = _sensitivity(by_ctrl, metric, out)
    lines += text
    if sens:
        files.append(sens)
    heat, text = _heatmap(results, controllers, metric, out)
    lines += text
    if heat:
        files.append(heat)
    rates, text = _failures(results, controllers, out)
    lines += text
    files.append(rates)
    conv, text = _convergence(by_ctrl, metric, out)
    lines += text
    files.append(conv)
    lines += ["", "## Figures", ""] + [f"![{f.stem}]({f.name})" for f in files]
    summary = out / "summary.md"
    summary.write_text("\n".join(lines) + "\n")
    return [*files, summary]


def _overview(results: list[dict], controllers: list[str]) -> list[str]:
    statuses: dict[str, int] = {}
    for r in results:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    draws = len({r["draw"] for r in results})
    points = len({r["point"] for r in results})
    cpu = sum(r.get("cpu_s") or 0.0 for r in results)
    lines = [
        f"{len(results)} runs in the journal: {draws} draws x {points} gain points x "
        f"{', '.join(controllers)}; "
        + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()))
        + f"; {cpu:.0f} s of CPU in the runs.",
        "",
        "| controller | runs ok | path RMS median m | path RMS p95 m | path max p95 m | "
        "recovery median s | recovery p95 s | saturated median s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in controllers:
        mine = [r for r in results if r["controller"] == c and r.get("status") == "ok"]
        row = [c, str(len(mine))]
        for name, q in (
            ("path_rms", 50),
            ("path_rms", 95),
            ("path_max", 95),
            ("recovery_path", 50),
            ("recovery_path", 95),
            ("saturated_s", 50),
        ):
            v = _metric(mine, name)
            if name == "recovery_path":  # never back: beyond every time
                v = np.where(np.isnan(v), np.inf, v)
            row.append(_fmt(_percentile(v, q)) if v.size else "-")
        lines.append("| " + " | ".join(row) + " |")
    return lines


def _percentile(v: np.ndarray, q: float) -> float:
    """The q-th percentile, inf where it falls among runs that never got there (between two
    infs the interpolation would give nan)."""
    with np.errstate(invalid="ignore"):
        x = float(np.percentile(v, q))
    return math.inf if math.isnan(x) and np.isinf(v).any() else x


def _fmt(x: float) -> str:
    if math.isinf(x):
        return "never"
    return "-" if math.isnan(x) else f"{x:.4g}"


def _cdfs(by_ctrl: dict[str, list[dict]], out: Path) -> Path:
    fig, axes = _figure(1, 2, figsize=(11, 4))
    for c, rs in by_ctrl.items():
        for ax, name in zip(axes, ("path_rms", "recovery_path"), strict=True):
            v = _metric(rs, name)
            finite = np.sort(v[np.isfinite(v)])
            if not len(v):
                continue
            p = np.arange(1, finite.size + 1) / v.size
            ax.step(finite, p, where="post", color=COLOURS.get(c), label=f"{c} (n={v.size})")
    axes[0].set(xlabel="3-D path error, RMS over the run (m)", ylabel="share of runs", xscale="log")
    axes[0].set_title("CDF of the path error")
    axes[1].set(xlabel="recovery into 5 cm after the disturbance (s)", ylabel="share of runs")
    axes[1].set_title("CDF of the recovery time (never: not reached)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
        ax.set_ylim(0, 1.02)
    return _save(fig, out / "cdf.png")


def _paired(ok: list[dict], controllers: list[str], metric: str, out: Path):
    if not {"ladrc", "pid"} <= set(controllers):
        return None, ["", "## Paired differences", "", "Only one controller was flown."]
    pairs: dict[tuple[int, int], dict[str, float]] = {}
    for r in ok:
        v = (r.get("metrics") or {}).get(metric)
        if v is not None:
            pairs.setdefault((r["draw"], r["point"]), {})[r["controller"]] = float(v)
    d = np.array([p["ladrc"] - p["pid"] for p in pairs.values() if len(p) == 2])
    text = ["", f"## Paired differences ({metric}, LADRC - PID on the same draw)", ""]
    if d.size == 0:
        return None, [*text, "No draw was flown by both controllers."]
    better = int(np.count_nonzero(d < 0))
    lo, hi = wilson(better, d.size)
    share = (
        f"LADRC is better on {better} of {d.size} paired draws ({better / d.size:.1%}, Wilson 95 % "
        f"interval {lo:.1%}-{hi:.1%})"
    )
    text.append(
        f"{share}; median difference {np.median(d):.4g}, 5-95 % "
        f"{np.percentile(d, 5):.4g} to {np.percentile(d, 95):.4g}."
    )
    fig, axes = _figure(1, 2, figsize=(11, 4.4))
    fig.suptitle(share)
    axes[0].hist(d, bins=min(50, max(5, d.size // 5)), color="tab:green")
    axes[0].axvline(0.0, color="k", lw=1)
    axes[0].set(xlabel=f"{metric}: LADRC - PID", ylabel="draws", title="paired differences")
    axes[1].plot(np.sort(d), np.arange(1, d.size + 1) / d.size, color="tab:green")
    axes[1].axvline(0.0, color="k", lw=1)
    rate = better / d.size
    axes[1].errorbar(
        [0.0], [rate], yerr=[[rate - lo], [hi - rate]], fmt="o", color="k", capsize=5,
        label=f"LADRC better: {rate:.1%} of {d.size} (Wilson 95 %)",
    )  # fmt: skip
    axes[1].legend(loc="lower right")
    axes[1].set(xlabel=f"{metric}: LADRC - PID", ylabel="share of draws", title="their CDF")
    for ax in axes:
        ax.grid(alpha=0.3)
    return _save(fig, out / "paired.png", share), text


def _inputs(r: dict) -> dict:
    """A run's drawn inputs and its gains (``gain.all.wc``): what its metric may depend on."""
    gains = {f"gain.{a}.{k}": v for a, k, v in r.get("gains") or ()}
    return {**(r.get("inputs") or {}), **gains}


def _sensitivity(by_ctrl: dict[str, list[dict]], metric: str, out: Path):
    names: dict[str, None] = {}
    for rs in by_ctrl.values():
        for r in rs:
            for k, v in _inputs(r).items():
                if isinstance(v, int | float):
                    names.setdefault(k)
    text = ["", f"## Sensitivity (Spearman rank correlation with {metric})", ""]
    if not names:
        return None, [*text, "The campaign draws no numeric input."]
    rho: dict[str, list[float]] = {}
    for c, rs in by_ctrl.items():
        y = _metric(rs, metric)
        rho[c] = []
        for name in names:
            x = np.array([float(_inputs(r).get(name, np.nan)) for r in rs])
            ok = np.isfinite(x) & np.isfinite(y)
            if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
                rho[c].append(0.0)
            else:
                rho[c].append(float(stats.spearmanr(x[ok], y[ok]).statistic))
    labels = list(names)
    fig, ax = _figure(figsize=(9, 0.45 * len(labels) + 1.5))
    width = 0.8 / max(1, len(rho))
    for k, (c, values) in enumerate(rho.items()):
        pos = np.arange(len(labels)) + k * width
        ax.barh(pos, values, height=width, color=COLOURS.get(c), label=c)
    ax.set_yticks(np.arange(len(labels)) + width * (len(rho) - 1) / 2, labels)
    ax.axvline(0.0, color="k", lw=1)
    ax.set(xlabel=f"rank correlation with {metric}", xlim=(-1, 1), title="sensitivity")
    ax.grid(alpha=0.3, axis="x")
    ax.legend()
    for c, values in rho.items():
        top = sorted(zip(labels, values, strict=True), key=lambda kv: -abs(kv[1]))[:3]
        text.append(f"- {c}: " + ", ".join(f"{k} {v:+.2f}" for k, v in top))
    return _save(fig, out / "sensitivity.png"), text


def _gain(r: dict, axis_key: tuple[str, str] | None) -> float | None:
    """The run's value of a swept gain; None for one not swept (the nominal value)."""
    for a, k, v in r.get("gains") or ():
        if (a, k) == axis_key:
            return float(v)
    return None


def _heatmap(results: list[dict], controllers: list[str], metric: str, out: Path):
    text = ["", f"## Gains: 95th percentile of {metric} over the draws", ""]
    keys = [
        next((k for k in (("all", g), ("x", g)) if any(_gain(r, k) for r in results)), None)
        for g in ("wc", "w0")
    ]
    wc_key, w0_key = keys
    if wc_key is None and w0_key is None:
        return None, [*text, "The campaign sweeps neither wc nor w0 (gains.all or gains.x)."]
    wcs = sorted({_gain(r, wc_key) for r in results} - {None}) or [None]
    w0s = sorted({_gain(r, w0_key) for r in results} - {None}) or [None]
    fig, axes = _figure(1, len(controllers), figsize=(5.5 * len(controllers), 4.5), squeeze=False)
    for ax, c in zip(axes[0], controllers, strict=True):
        grid = np.full((len(w0s), len(wcs)), np.nan)
        blank = {}
        for i, w0 in enumerate(w0s):
            for j, wc in enumerate(wcs):
                cell = [
                    r
                    for r in results
                    if r["controller"] == c and _gain(r, wc_key) == wc and _gain(r, w0_key) == w0
                ]
                v = _metric([r for r in cell if r.get("status") == "ok"], metric)
                v = v[np.isfinite(v)]
                if v.size:
                    grid[i, j] = np.percentile(v, 95)
                elif cell:
                    refused = all(r.get("status") == "refused" for r in cell)
                    blank[i, j] = "refused" if refused else "failed"
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(wcs)), [_tick(v) for v in wcs])
        ax.set_yticks(range(len(w0s)), [_tick(v) for v in w0s])
        ax.set(
            xlabel=f"wc ({_axis(wc_key)}), rad/s", ylabel=f"w0 ({_axis(w0_key)}), rad/s", title=c
        )
        middle = np.nanmean(grid) if np.isfinite(grid).any() else 0.0
        for i in range(len(w0s)):
            for j in range(len(wcs)):
                if np.isfinite(grid[i, j]):
                    colour = "k" if grid[i, j] > middle else "w"
                    ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", color=colour)
                elif (i, j) in blank:
                    ax.text(j, i, blank[i, j], ha="center", va="center", color="k")
        fig.colorbar(image, ax=ax, label=f"p95 {metric}")
        if np.isfinite(grid).any():
            i, j = np.unravel_index(np.nanargmin(grid), grid.shape)
            text.append(
                f"- {c}: lowest p95 {grid[i, j]:.4g} at wc = {_tick(wcs[j])}, w0 = {_tick(w0s[i])}"
            )
        if blank:
            text.append(
                f"- {c}: no run flown at "
                + ", ".join(
                    f"(wc {_tick(wcs[j])}, w0 {_tick(w0s[i])}): {w}" for (i, j), w in blank.items()
                )
            )
    return _save(fig, out / "gains_p95.png"), text


def _tick(v: float | None) -> str:
    return "nominal" if v is None else f"{v:g}"


def _axis(key: tuple[str, str] | None) -> str:
    return "nominal" if key is None else key[0]


def _failures(results: list[dict], controllers: list[str], out: Path):
    text = ["", "## Failure rates (not flown to the end, or never back within 5 cm)", ""]
    fig, ax = _figure(figsize=(6, 4))
    for k, c in enumerate(controllers):
        mine = [r for r in results if r["controller"] == c]
        n = len(mine)
        f = sum(failed(r) for r in mine)
        lo, hi = wilson(f, n)
        rate = f / n if n else math.nan
        ax.errorbar(
            [k], [rate], yerr=[[rate - lo], [hi - rate]], fmt="o", color=COLOURS.get(c), capsize=6
        )
        refused = sum(r["status"] == "refused" for r in mine)
        text.append(
            f"- {c}: {f} of {n} ({rate:.1%}, 95 % interval {lo:.1%}-{hi:.1%}); "
            f"of them refused gains {refused}"
        )
    ax.set_xticks(range(len(controllers)), controllers)
    ax.set(ylabel="failure rate (Wilson 95 %)", title="failures", ylim=(0, None))
    ax.set_xlim(-0.5, len(controllers) - 0.5)
    ax.grid(alpha=0.3)
    return _save(fig, out / "failures.png"), text


def _convergence(by_ctrl: dict[str, list[dict]], metric: str, out: Path):
    text = ["", f"## Convergence: 95th percentile of {metric} against the number of draws", ""]
    first = fewest_runs(0.95, 0.95)
    fig, ax = _figure(figsize=(7, 4))
    for c, rs in by_ctrl.items():
        ordered = sorted(rs, key=lambda r: (r["draw"], r["point"]))
        v = _metric(ordered, metric)
        v = v[np.isfinite(v)]
        if v.size < 2:
            continue
        ns = np.unique(np.linspace(2, v.size, min(60, v.size - 1)).astype(int))
        p95, lo, hi = [], [], []
        for n in ns:
            s = np.sort(v[:n])
            p95.append(np.percentile(s, 95))
            interval = quantile_interval(int(n), 0.95, 0.95)
            low, high = interval.bounds(s) if interval else (np.nan, np.nan)
            lo.append(low)
            hi.append(high)
        colour = COLOURS.get(c)
        ax.plot(ns, p95, color=colour, label=c)
        banded = np.isfinite(lo)
        ax.fill_between(ns, lo, hi, where=banded, color=colour, alpha=0.2, lw=0)
        text.append(_p95_line(c, np.sort(v), p95[-1]))
    if any(len(rs) >= first for rs in by_ctrl.values()):
        ax.axvline(first, color="k", lw=0.8, ls=":", label=f"{first} runs: first 95 % interval")
    ax.set(xlabel="runs (in draw order)", ylabel=f"p95 of {metric}", title="has it converged?")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, out / "convergence.png"), text


def _p95_line(controller: str, ordered: np.ndarray, p95: float) -> str:
    """The p95 of the sorted draws with its 95 % interval and the coverage it really has, or
    why there is none and the one-sided bound there is."""
    n = ordered.size
    head = f"- {controller}: p95 {p95:.4g} over {n} runs"
    interval = quantile_interval(n, 0.95, 0.95)
    if interval is not None:
        low, high = interval.bounds(ordered)
        half = f"; half-width {(high - low) / 2.0 / p95:.1%} of it" if p95 else ""
        return (
            f"{head}, interval {low:.4g}-{high:.4g} of coverage {interval.coverage:.1%} "
            f"(order statistics {interval.lower + 1} and {interval.upper + 1} of {n}){half}"
        )
    text = f"{head}; too few runs (n < {fewest_runs(0.95, 0.95)}) for a 95 % interval of the p95"
    bound = quantile_lower_bound(n, 0.95, 0.95)
    if bound is not None:
        low, _ = bound.bounds(ordered)
        text += (
            f"; one-sided: the p95 is at least {low:.4g} (order statistic {bound.lower + 1}, "
            f"coverage {bound.coverage:.1%})"
        )
    return text
