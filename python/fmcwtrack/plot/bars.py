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
    for i, m in enumerate(metrics):
        # None: a metric without a value (e.g. BBOR with no confirmed track): no bar.
        vals = [np.nan if (v := results[c].get(m)) is None else v for c in cases]
        ax.bar(x + (i - (len(metrics) - 1) / 2) * width, vals, width, label=m)
    ax.set_xticks(x, cases, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8, ncol=len(metrics))
    ax.set_title(title or "metrics")
    return save(fig, path)
