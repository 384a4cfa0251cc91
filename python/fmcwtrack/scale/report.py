"""``fmcwtrack report --batch RESULTS``: tables and plots across the recordings of a batch,
sweep or tune results table."""

from __future__ import annotations

import math
import os

from ..io.atomic import atomic_write
from .engine import read_table

SHOWN = ("mota", "idf1", "id_switches", "f1", "cme", "bbor", "gospa")


def _f(v, key=""):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if key == "id_switches" or isinstance(v, int):
        return str(int(v))
    return f"{v:.3f}"


def _mean(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None and not r.get("error")]
    return sum(vals) / len(vals) if vals else None


def write_batch_report(results: str, out: str) -> str:
    """Writes ``out/report.md`` (and ``out/batch.png``); returns the report's path."""
    rows = read_table(results)
    os.makedirs(out, exist_ok=True)
    configs = list(dict.fromkeys(r.get("config") or "default" for r in rows))
    with_truth = [r for r in rows if r.get("idf1") is not None]
    lines = [
        "# fmcwtrack batch report",
        "",
        f"Results: `{results}`: {len(rows)} runs, {len({r['recording'] for r in rows})} recordings, "
        f"{len(configs)} configuration(s); {sum(1 for r in rows if r.get('error'))} failed; "
        f"{len(with_truth)} with truth.",
        "",
        "## Summary by configuration",
        "",
        "| configuration | runs | " + " | ".join(k.upper() for k in SHOWN) + " |",
        "|---|---|" + "---|" * len(SHOWN),
    ]
    for c in configs:
        sub = [r for r in rows if (r.get("config") or "default") == c]
        lines.append(
            f"| {c} | {len(sub)} | " + " | ".join(_f(_mean(sub, k), k) for k in SHOWN) + " |"
        )
    tags = sorted({t for r in rows for t in (r.get("tags") or "").split()})
    if tags:
        lines += [
            "",
            "## Summary by tag",
            "",
            "| tag | configuration | runs | MOTA | IDF1 |",
            "|---|---|---|---|---|",
        ]
        for t in tags:
            for c in configs:
                sub = [
                    r
                    for r in rows
                    if t in (r.get("tags") or "").split() and (r.get("config") or "default") == c
                ]
                if sub:
                    lines.append(
                        f"| {t} | {c} | {len(sub)} | {_f(_mean(sub, 'mota'))} | {_f(_mean(sub, 'idf1'))} |"
                    )
    lines += [
        "",
        "## Per recording",
        "",
        "| recording | configuration | tracks | coverage | "
        + " | ".join(k.upper() for k in SHOWN)
        + " | error |",
        "|---|---|---|---|" + "---|" * len(SHOWN) + "---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['recording']} | {r.get('config') or 'default'} | {_f(r.get('tracks'), 'id_switches')} | "
            f"{_f(r.get('coverage'))} | "
            + " | ".join(_f(r.get(k), k) for k in SHOWN)
            + f" | {r.get('error') or ''} |"
        )
    if _plot(rows, configs, os.path.join(out, "batch.png")):
        lines += ["", "![MOTA and IDF1 per recording](batch.png)"]
    path = os.path.join(out, "report.md")
    with atomic_write(path) as f:
        f.write("\n".join(lines) + "\n")
    return path


def _plot(rows, configs, path) -> bool:
    rows = [r for r in rows if r.get("idf1") is not None]
    if not rows:
        return False
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - plot extra
        return False
    recs = list(dict.fromkeys(r["recording"] for r in rows))
    fig, axes = plt.subplots(
        2, 1, figsize=(max(6, 0.45 * len(recs) * len(configs) + 2), 6), sharex=True
    )
    width = 0.8 / len(configs)
    for ax, key in zip(axes, ("mota", "idf1"), strict=True):
        for j, c in enumerate(configs):
            vals = {r["recording"]: r[key] for r in rows if (r.get("config") or "default") == c}
            xs = [i + (j - (len(configs) - 1) / 2) * width for i in range(len(recs))]
            ax.bar(xs, [vals.get(n, 0.0) or 0.0 for n in recs], width, label=c)
        ax.set_ylabel(key.upper())
        ax.set_ylim(min(0.0, min((r[key] or 0.0) for r in rows)), 1.05)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_title("per recording")
    if len(configs) > 1:
        axes[0].legend(ncol=min(len(configs), 6), fontsize=8)
    axes[1].set_xticks(range(len(recs)))
    axes[1].set_xticklabels(recs, rotation=60, ha="right", fontsize=8)
    fig.tight_layout()
    with atomic_write(path, "wb") as f:
        fig.savefig(f, format="png", dpi=100)
    plt.close(fig)
    return True
