"""A campaign's figures, each returned as a matplotlib Figure (for a notebook) and written
by `plot_campaign`:

- success_rate.png: for every pair of grid keys a heatmap of the success rate over the
  judged runs, pooled over the other keys, each cell annotated with herded/judged; with
  one grid key, the rate per value with its 95 % Wilson interval;
- outcomes.png: the outcomes of every cell as stacked bars (errors apart, in black);
- herding_times.png: the herding times (detection to every attacker in S) of the herded runs.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from .journal import OUTCOMES
from .spec import Campaign

OUTCOME_COLOURS = {"herded": "#2e9e44", "contained": "#8fd18f", "escaped": "#f0a030", "breached": "#d62728", "collision": "#8e44ad",
                   "timeout": "#9e9e9e", "error": "#222222"}


def _pyplot():
    # No backend forced: headless, matplotlib falls back to Agg itself; in a notebook the
    # returned figures show inline.
    import matplotlib.pyplot as plt

    return plt


def _sorted_values(cells: list[dict], key: str) -> list:
    # By equality, not hashing: a grid value may be a range [lo, hi] (a list).
    values: list = []
    for c in cells:
        if c[key] not in values:
            values.append(c[key])
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return sorted(values)
    return values


def _label(value) -> str:
    if isinstance(value, list):  # a range [lo, hi]
        return "-".join(_label(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def pooled_rates(cells: list[dict], x: str, y: str) -> tuple[list, list, np.ndarray, np.ndarray]:
    """(x values, y values, herded[y, x], judged[y, x]) summed over the other grid keys."""
    xs, ys = _sorted_values(cells, x), _sorted_values(cells, y)
    herded = np.zeros((len(ys), len(xs)), dtype=int)
    judged = np.zeros_like(herded)
    for c in cells:
        i, j = ys.index(c[y]), xs.index(c[x])
        herded[i, j] += c["herded"]
        judged[i, j] += c["judged"]
    return xs, ys, herded, judged


def success_rate_figure(campaign: Campaign, cells: list[dict]):
    plt = _pyplot()
    keys = list(campaign.grid)
    if len(keys) == 1:
        key = keys[0]
        xs = _sorted_values(cells, key)
        fig, ax = plt.subplots(figsize=(max(5.0, 0.8 * len(xs) + 2), 4), dpi=110)
        by_value = {c[key]: c for c in cells}  # one key: one cell per value
        k = [by_value[v]["herded"] for v in xs]
        n = [by_value[v]["judged"] for v in xs]
        rates = np.array([kk / nn if nn else 0.0 for kk, nn in zip(k, n)])
        low = np.array([by_value[v]["wilson_low"] for v in xs])
        high = np.array([by_value[v]["wilson_high"] for v in xs])
        pos = np.arange(len(xs))  # categorical: one tick per value, never 2.5 between 2 and 3
        ax.bar(pos, rates, color=OUTCOME_COLOURS["herded"], alpha=0.8)
        judged = np.array(n) > 0
        ax.errorbar(pos[judged], rates[judged], yerr=[(rates - low)[judged], (high - rates)[judged]],
                    fmt="none", ecolor="k", capsize=4)
        for p, kk, nn in zip(pos, k, n):
            ax.annotate(f"{kk}/{nn}" if nn else "no judged run", (p, 1.02), ha="center", fontsize=9)
        ax.set_xticks(pos, [_label(v) for v in xs])
        ax.set_xlabel(key)
        ax.set_ylabel("success rate (herded / judged)")
        ax.set_ylim(0, 1.1)
        ax.grid(axis="y", alpha=0.3)
        fig.suptitle(f"{campaign.name}: success rate with 95 % Wilson intervals")
        fig.tight_layout()
        return fig
    pairs = list(itertools.combinations(keys, 2))
    cols = min(3, len(pairs))
    rows = -(-len(pairs) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), dpi=110, squeeze=False)
    cmap = plt.get_cmap("RdYlGn").with_extremes(bad="#dddddd")  # grey: no judged run
    image = None
    for ax, (x, y) in zip(axes.flat, pairs):
        xs, ys, herded, judged = pooled_rates(cells, x, y)
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = np.where(judged > 0, herded / np.maximum(judged, 1), np.nan)
        image = ax.imshow(np.ma.masked_invalid(rate), cmap=cmap, vmin=0, vmax=1, origin="lower", aspect="auto")
        for i, j in itertools.product(range(len(ys)), range(len(xs))):
            text = f"{herded[i, j]}/{judged[i, j]}" if judged[i, j] else "-"
            ax.text(j, i, text, ha="center", va="center", fontsize=9,
                    color="k" if judged[i, j] == 0 or 0.25 < rate[i, j] < 0.85 else "w")
        ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
        ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        others = [k for k in keys if k not in (x, y)]
        ax.set_title("pooled over " + ", ".join(others) if others else f"{y} against {x}", fontsize=9)
    for ax in axes.flat[len(pairs):]:
        ax.set_visible(False)
    fig.colorbar(image, ax=axes.ravel().tolist(), label="success rate (herded / judged)", shrink=0.9)
    fig.suptitle(f"{campaign.name}: success rate per pair of grid keys (herded/judged in each cell)")
    return fig


def outcomes_figure(campaign: Campaign, cells: list[dict]):
    plt = _pyplot()
    keys = list(campaign.grid)
    fig, ax = plt.subplots(figsize=(min(30.0, max(6.0, 0.45 * len(cells) + 3)), 4.5), dpi=110)
    pos = np.arange(len(cells))
    bottom = np.zeros(len(cells))
    for outcome in OUTCOMES:
        counts = np.array([c["outcomes"][outcome] for c in cells], dtype=float)
        ax.bar(pos, counts, bottom=bottom, color=OUTCOME_COLOURS[outcome], label=outcome, width=0.8)
        bottom += counts
    labels = ["\n".join(f"{k} = {_label(c[k])}" for k in keys) for c in cells]
    ax.set_xticks(pos, labels, fontsize=7 if len(keys) > 1 else 9, rotation=90 if len(cells) > 12 else 0)
    ax.set_ylabel("runs")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=9, title="outcome")
    ax.set_title(f"{campaign.name}: outcomes per cell")
    fig.tight_layout()
    return fig


def herding_times_figure(campaign: Campaign, table: list[dict]):
    plt = _pyplot()
    times = [r["herding_time"] for r in table if r["outcome"] == "herded" and r["herding_time"] is not None]
    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    if times:
        ax.hist(times, bins=min(30, max(5, len(times) // 5)), color=OUTCOME_COLOURS["herded"], edgecolor="k", lw=0.5)
    else:
        ax.text(0.5, 0.5, "no herded run", ha="center", va="center", transform=ax.transAxes)
    ax.yaxis.get_major_locator().set_params(integer=True)  # counts: no tick at 2.5
    ax.set_xlabel("herding time: detection to every attacker in S [s]")
    ax.set_ylabel("runs")
    ax.set_title(f"{campaign.name}: {len(times)} herded runs")
    fig.tight_layout()
    return fig


def plot_campaign(campaign: Campaign, table: list[dict], cells: list[dict], out: Path) -> dict[str, Path]:
    """Write the three figures into `out`; returns their paths by name."""
    plt = _pyplot()
    written = {}
    for name, fig in (("success_rate", success_rate_figure(campaign, cells)),
                      ("outcomes", outcomes_figure(campaign, cells)),
                      ("herding_times", herding_times_figure(campaign, table))):
        written[name] = out / f"{name}.png"
        fig.savefig(written[name], bbox_inches="tight")
        plt.close(fig)
    return written
