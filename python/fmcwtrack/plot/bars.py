"""Grouped metric bars: one group per case, one bar per metric."""

from __future__ import annotations

import os

import numpy as np

from ._mpl import pyplot, save


def metric_bars(
    path: str | os.PathLike,
    results: dict[str, dict[str, float]],
    metrics=("f1", "mota", "idf1", "bbor"),
    title: str | None = None,
) -> str:
    plt = pyplot()
    cases = list(results)
    x = np.arange(len(cases))
    width = 0.8 / max(1, len(metrics))
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(cases) + 2), 4))
    lowest = 0.0
    for i, m in enumerate(metrics):
        vals = [_value(results[c].get(m)) for c in cases]
        if not all(np.isnan(vals)):
            lowest = min(lowest, float(np.nanmin(vals)))
        pos = x + (i - (len(metrics) - 1) / 2) * width
        bars = ax.bar(pos, vals, width, label=m)
        # The value on each bar; "n/a" where the metric is undefined (e.g. BBOR without a match).
        ax.bar_label(
            bars, labels=["" if np.isnan(v) else f"{v:.2f}" for v in vals], fontsize=7, padding=2
        )
        for px, v in zip(pos, vals, strict=True):
            if np.isnan(v):
                ax.text(px, 0.02, "n/a", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x, cases, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(lowest - 0.1 if lowest < 0 else 0.0, 1.3)  # MOTA can be negative; legend room
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8, ncol=len(metrics))
    ax.set_title(title or "metrics")
    return save(fig, path)


def _value(v) -> float:
    """A metric as a bar height: None and non-numbers are NaN (no bar, labelled n/a)."""
    try:
        return float(v) if v is not None else float("nan")
    except (TypeError, ValueError):
        return float("nan")
