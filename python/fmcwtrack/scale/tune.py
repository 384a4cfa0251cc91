"""Parameter tuning with Optuna on training recordings, reported on held-out ones.

The study (TPE sampler, seeded) lives in ``OUT/study.db`` (SQLite), so an interrupted ``tune``
resumes where it stopped. Its first trial is the base parameters (the defaults, or
``--params``/``--preset``), so the best trial is never worse than the base on the training
recordings. A trial's value is the mean of the objective metric (IDF1 or MOTA) over every
training recording; a recording that fails counts 0. Each trial's runs go through the same Dask
units and part files as ``batch``, so a repeated configuration is not run twice. The test
recordings are run only after the search, with the base and the best parameters.
"""

from __future__ import annotations

import math
import os
import sys

from ..errors import FmcwtrackError
from ..io.atomic import atomic_write
from . import engine
from .space import Space, to_toml, with_overrides

OBJECTIVES = ("idf1", "mota")
AGGREGATES = ("mean", "worst-group", "worst-recording", "constrained")
#: Weight of the mean gain beside the worst group's gain in the worst-group value (ties only).
_MEAN_TIE_WEIGHT = 1e-3


def _mean(vals):
    vals = [v for v in vals if v is not None]
    return sum(vals) / len(vals) if vals else None


def _value(rows, objective):
    return sum((r.get(objective) or 0.0) if r.get("error") is None else 0.0 for r in rows) / len(
        rows
    )


def group_of(rec, split_tags) -> str:
    """The group of a recording: its tags other than the split tags, or its name if none."""
    rest = [t for t in rec.tags if t not in split_tags]
    return " ".join(rest) if rest else rec.name


def group_means(per_recording: dict, groups: dict) -> dict:
    """Mean of ``per_recording`` values (None counts 0) per group, groups in first-seen order."""
    acc: dict[str, list] = {}
    for name, v in per_recording.items():
        acc.setdefault(groups[name], []).append(v or 0.0)
    return {g: sum(vs) / len(vs) for g, vs in acc.items()}


def group_gains(per_recording: dict, base_per_recording: dict, groups: dict) -> list:
    """Each group's mean gain over the base, groups in first-seen order."""
    now, base = group_means(per_recording, groups), group_means(base_per_recording, groups)
    return [now[g] - base[g] for g in now]


def worst_group_value(per_recording: dict, base_per_recording: dict, groups: dict) -> float:
    """The smallest gain over the base among the groups, plus a thousandth of the mean gain."""
    gains = group_gains(per_recording, base_per_recording, groups)
    return min(gains) + _MEAN_TIE_WEIGHT * sum(gains) / len(gains)


def _enqueue_base(study, space: Space, base: dict) -> None:
    start = {}
    for name, v in space.current(base).items():
        d = next(x for x in space.dims if x.name == name)
        if v is None:  # unset (a mode-dependent default): the sampler draws it in trial 0
            continue
        ok = v in d.values if d.values is not None else (d.low <= v <= d.high)
        if ok:
            start[name] = v
    study.enqueue_trial(start, user_attrs={"base": True}, skip_if_exists=True)


def run_tune(
    client,
    space: Space,
    base: dict,
    train: list,
    test: list,
    out: str,
    trials: int,
    objective: str = "idf1",
    seed: int = 0,
    gate: float = 2.0,
    progress: bool = True,
    timeout: float | None = None,
    aggregate: str = "mean",
    split_tags: tuple[str, ...] = ("train", "test"),
) -> dict:
    """Runs (or resumes) the study; returns a summary dict (also written to OUT)."""
    if aggregate not in AGGREGATES:
        raise FmcwtrackError(f"aggregate must be one of {', '.join(AGGREGATES)}, got {aggregate!r}")
    try:
        import optuna
    except ImportError:  # pragma: no cover - an extra
        raise FmcwtrackError("tune needs optuna: pip install 'fmcwtrack[scale]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{os.path.abspath(os.path.join(out, 'study.db'))}"
    # constrained: TPE models the feasible region (no training group lowered) beside the mean;
    # Optuna >= 5 reads the constraint the trial sets, older ones call constraints_func.
    new_api = hasattr(optuna.trial.Trial, "set_constraint")
    constraints = _constraint if aggregate == "constrained" and not new_api else None
    study = optuna.create_study(
        study_name="fmcwtrack-tune",
        storage=storage,
        direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=seed, constraints_func=constraints),
        load_if_exists=True,
    )
    if not study.trials:
        _enqueue_base(study, space, base)
    parts = os.path.join(out, "parts")
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    remaining = max(0, trials - len(complete))
    if complete:
        print(f"resuming the study in {out}: {len(complete)} of {trials} trials done")
    groups = {r.name: group_of(r, split_tags) for r in train + test}

    def objective_fn(trial):
        point = space.suggest(trial)
        table = with_overrides(base, point)
        units = engine.make_units(train, [(f"trial{trial.number}", table, point)], gate)
        rows, _ = engine.run_units(client, units, parts, progress=False)
        per = {r["recording"]: (r.get(objective) if r.get("error") is None else 0.0) for r in rows}
        trial.set_user_attr("per_recording", per)
        trial.set_user_attr("failed", sum(1 for r in rows if r.get("error")))
        if aggregate == "mean":
            return _value(rows, objective)
        base_trial = _base_trial(study)
        is_base = base_trial is None or base_trial.number == trial.number
        base_per = None if is_base else base_trial.user_attrs["per_recording"]
        if aggregate == "constrained":
            loss = 0.0 if is_base else max(0.0, -min(group_gains(per, base_per, groups)))
            trial.set_user_attr("group_loss", loss)
            if new_api:
                trial.set_constraint("group_loss", loss)
            return _value(rows, objective)
        if is_base:
            return 0.0
        # worst-recording: every training recording is its own group (a scene's seeds apart).
        by = groups if aggregate == "worst-group" else {r.name: r.name for r in train}
        return worst_group_value(per, base_per, by)

    from tqdm import tqdm

    bar = tqdm(
        total=remaining,
        desc="trials",
        unit="trial",
        file=sys.stderr,
        disable=not (progress and sys.stderr.isatty()),
    )

    def tick(study_, trial_):
        bar.update(1)
        best = _best_trial(study_, aggregate)
        if best is not None:
            bar.set_postfix_str(f"best {objective.upper()} {best.value:.4f}")

    try:
        if remaining:
            study.optimize(
                objective_fn, n_trials=remaining, timeout=timeout, callbacks=[tick], catch=()
            )
    finally:
        bar.close()
    return finish(
        client, study, space, base, train, test, out, objective, gate, progress, aggregate, groups
    )


def _constraint(trial) -> tuple[float]:
    """Optuna constraint of the constrained aggregate: feasible (<= 0) when no group lost."""
    return (trial.user_attrs.get("group_loss", 0.0),)


def _best_trial(study, aggregate):
    """The best completed trial; for the constrained aggregate, among the feasible ones (the
    highest value, the earliest on ties)."""
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if aggregate == "constrained":
        done = [t for t in done if t.user_attrs.get("group_loss", 0.0) <= 0.0]
    return max(done, key=lambda t: (t.value, -t.number)) if done else None


def _base_trial(study):
    """The completed trial of the base parameters, if any."""
    import optuna

    return next(
        (
            t
            for t in study.trials
            if t.user_attrs.get("base") and t.state == optuna.trial.TrialState.COMPLETE
        ),
        None,
    )


def finish(
    client,
    study,
    space,
    base,
    train,
    test,
    out,
    objective,
    gate,
    progress,
    aggregate="mean",
    groups=None,
) -> dict:
    best = _best_trial(study, aggregate)
    best_table = with_overrides(base, best.params)
    with atomic_write(os.path.join(out, "best.toml")) as f:
        f.write(
            to_toml(
                best_table,
                f"fmcwtrack tune: best of {len(study.trials)} trials, trial {best.number}, "
                f"train {objective.upper()} {best.value:.4f}\nuse with: fmcwtrack track --params best.toml",
            )
        )
    configs = [("base", base, {}), ("best", best_table, dict(best.params))]
    units = engine.make_units(train + test, configs, gate)
    rows, _ = engine.run_units(
        client, units, os.path.join(out, "parts"), progress=progress, desc="train+test"
    )
    train_names = {r.name for r in train}
    for r in rows:
        r["split"] = "train" if r["recording"] in train_names else "test"
    engine.write_table(rows, os.path.join(out, "tune"))
    trial_rows = [
        {
            "trial": t.number,
            "state": t.state.name,
            "value": t.value,
            **{f"param.{k}": v for k, v in t.params.items()},
        }
        for t in study.trials
    ]
    engine.write_table_rows(trial_rows, os.path.join(out, "trials"))
    summary = _summary(rows, objective, best, study)
    summary["aggregate"] = aggregate
    summary["by_group"] = _by_group(summary, groups or {r.name: r.name for r in train + test})
    _plots(study, out, objective, summary)
    _report(out, summary, space, base, best_table, train, test)
    return summary


def _summary(rows, objective, best, study) -> dict:
    out = {
        "objective": objective,
        "trials": len(study.trials),
        "best_trial": best.number,
        "best_params": dict(best.params),
        "by_split": {},
    }
    for split in ("train", "test"):
        per = {}
        for r in rows:
            if r["split"] != split:
                continue
            per.setdefault(r["recording"], {})[r["config"]] = r
        out["by_split"][split] = per
        for cfg in ("base", "best"):
            for key in OBJECTIVES:
                out[f"{split}_{cfg}_{key}"] = _mean(
                    [v[cfg].get(key) for v in per.values() if cfg in v]
                )
    base_trial = next((t for t in study.trials if t.user_attrs.get("base")), None)
    out["base_train_value"] = base_trial.value if base_trial is not None else None
    out["best_is_base"] = base_trial is not None and base_trial.number == best.number
    return out


def _by_group(s, groups) -> dict:
    """Per split and group: the base and best mean of each metric, and the worst group's gain."""
    out = {}
    for split in ("train", "test"):
        per = s["by_split"][split]
        table = {}
        for cfg in ("base", "best"):
            for key in OBJECTIVES:
                vals = {n: v[cfg].get(key) for n, v in per.items() if cfg in v}
                for g, m in group_means(vals, groups).items():
                    table.setdefault(g, {})[f"{cfg}_{key}"] = m
        out[split] = table
        gains = [v["best_" + s["objective"]] - v["base_" + s["objective"]] for v in table.values()]
        s[f"{split}_worst_group_gain"] = min(gains) if gains else None
    return out


def _plots(study, out, objective, summary) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - plot extra
        return
    done = [t for t in study.trials if t.value is not None]
    fig, ax = plt.subplots(figsize=(7, 4))
    xs = [t.number for t in done]
    ys = [t.value for t in done]
    best_so_far = [max(ys[: i + 1]) for i in range(len(ys))]
    ax.plot(xs, ys, "o", ms=3, alpha=0.6, label="trial")
    ax.plot(xs, best_so_far, "-", lw=2, label="best so far")
    if summary.get("base_train_value") is not None:
        ax.axhline(summary["base_train_value"], color="grey", ls="--", label="base parameters")
    ax.set_xlabel("trial")
    ax.set_ylabel(f"mean {objective.upper()} over training recordings")
    ax.set_title("fmcwtrack tune: optimisation history")
    ax.legend(loc="lower right")
    fig.tight_layout()
    with atomic_write(os.path.join(out, "history.png"), "wb") as f:
        fig.savefig(f, format="png", dpi=110)
    plt.close(fig)
    try:
        import optuna

        imp = optuna.importance.get_param_importances(study)
    except Exception:  # noqa: BLE001 - too few trials or one parameter: no importance plot
        imp = {}
    summary["importance"] = dict(imp)
    if imp:
        fig, ax = plt.subplots(figsize=(7, max(2.5, 1.2 + 0.4 * len(imp))))
        names = list(imp)[::-1]
        vals = [imp[n] for n in names]
        ax.barh(names, vals)
        for y, v in enumerate(vals):
            ax.text(v, y, f" {v:.2f}", va="center")
        ax.set_xlabel("importance (fANOVA)")
        ax.set_title("fmcwtrack tune: parameter importance")
        fig.tight_layout()
        with atomic_write(os.path.join(out, "importance.png"), "wb") as f:
            fig.savefig(f, format="png", dpi=110)
        plt.close(fig)


def _f(v):
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}"


def _report(out, s, space, base, best_table, train, test) -> None:
    obj = s["objective"].upper()
    how = {
        "mean": f"mean {obj} over the training recordings",
        "worst-group": f"the smallest {obj} gain over the base among the groups of training "
        "recordings",
        "worst-recording": f"the smallest {obj} gain over the base among the training recordings",
        "constrained": f"the mean {obj} over the training recordings, among the trials that "
        "lower no group of training recordings",
    }[s.get("aggregate", "mean")]
    lines = [
        "# fmcwtrack tune",
        "",
        f"Objective: {how}; {s['trials']} trials (TPE); best: trial {s['best_trial']}"
        + (" (the base parameters: no trial scored higher)." if s.get("best_is_base") else "."),
        f"Training recordings ({len(train)}): {', '.join(r.name for r in train)}.",
        f"Test recordings ({len(test)}, never seen by the tuner): {', '.join(r.name for r in test) or 'none'}.",
        "",
        "| parameter | base | best |",
        "|---|---|---|",
    ]
    cur = space.current(base)
    for d in space.dims:
        lines.append(
            f"| `{d.name}` | {cur[d.name]} | {s['best_params'].get(d.name, cur[d.name])} |"
        )
    lines += [
        "",
        "| split | base IDF1 | best IDF1 | base MOTA | best MOTA |",
        "|---|---|---|---|---|",
    ]
    for split in ("train", "test"):
        lines.append(
            f"| {split} | {_f(s[f'{split}_base_idf1'])} | {_f(s[f'{split}_best_idf1'])} | "
            f"{_f(s[f'{split}_base_mota'])} | {_f(s[f'{split}_best_mota'])} |"
        )
    for split in ("train", "test"):
        groups = s.get("by_group", {}).get(split) or {}
        if not groups:
            continue
        worst = s.get(f"{split}_worst_group_gain")
        lines += [
            "",
            f"## {split} groups (mean over each group's recordings)",
            "",
            f"Smallest {obj} gain over the groups: {_f(worst)}.",
            "",
            f"| group | base {obj} | best {obj} | gain |",
            "|---|---|---|---|",
        ]
        key = s["objective"]
        for g, v in groups.items():
            b, t = v.get(f"base_{key}"), v.get(f"best_{key}")
            gain = None if b is None or t is None else t - b
            mark = " (lower)" if gain is not None and gain < 0 else ""
            lines.append(f"| {g} | {_f(b)} | {_f(t)} | {_f(gain)}{mark} |")
    for split in ("train", "test"):
        per = s["by_split"][split]
        if not per:
            continue
        lines += [
            "",
            f"## {split} recordings",
            "",
            "| recording | base IDF1 | best IDF1 | base MOTA | best MOTA |",
            "|---|---|---|---|---|",
        ]
        for name, v in per.items():
            b, t = v.get("base", {}), v.get("best", {})
            lines.append(
                f"| {name} | {_f(b.get('idf1'))} | {_f(t.get('idf1'))} | "
                f"{_f(b.get('mota'))} | {_f(t.get('mota'))} |"
            )
    if s.get("importance"):
        lines += ["", "## Parameter importance (fANOVA)", ""]
        lines += [f"- `{k}`: {v:.3f}" for k, v in s["importance"].items()]
    lines += ["", "![history](history.png)", ""]
    if s.get("importance"):
        lines += ["![importance](importance.png)", ""]
    lines += [
        "Parameters: `best.toml` (use with `--params`). Rows: `tune.parquet`, `trials.parquet`.",
        "",
    ]
    with atomic_write(os.path.join(out, "report.md")) as f:
        f.write("\n".join(lines))
