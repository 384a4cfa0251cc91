"""fmcwtrack tune: Optuna search on the train recordings, reported on the test recordings."""

from __future__ import annotations

from . import _scale

NAME = "tune"
HELP = "tune parameters with Optuna (TPE) on train recordings; report on held-out test ones"
DESCRIPTION = (
    "Searches the space file (as for sweep) with Optuna's TPE sampler, maximising the mean "
    "IDF1 (or --objective mota) over the recordings tagged --train-tag; the study is kept in "
    "OUT/study.db, so re-running resumes it. The first trial is the base parameters. With "
    "--aggregate worst-group a trial scores instead its smallest gain over the base among the "
    "groups of training recordings (recordings sharing their other tags, such as one scene's "
    "seeds), so the best never lowers a training group; with --aggregate worst-recording every "
    "training recording is its own group; with --aggregate constrained a trial scores its mean, "
    "and only trials that lower no group can be the best (Optuna's constrained TPE). Then the "
    "base and the best parameters run on the train and on the --test-tag recordings, which the "
    "search never saw. Writes "
    "OUT/best.toml (ready for --params), OUT/report.md with OUT/history.png and "
    "OUT/importance.png, OUT/tune.parquet (train and test rows) and OUT/trials.parquet. "
    "Guide: docs/scale.md."
)
OUTPUTS = ()
OUTPUT_DIRS = ("out",)
OUTPUT_NAMES = (
    "best.toml",
    "report.md",
    "tune.parquet",
    "tune.csv",
    "trials.parquet",
    "trials.csv",
    "history.png",
    "importance.png",
    "study.db",
)
ORDER = 72


def add_arguments(p):
    p.add_argument("--space", required=True, metavar="SPACE.toml", help="the parameter space")
    p.add_argument(
        "--trials", type=int, default=100, metavar="N", help="trials in all (default: 100)"
    )
    p.add_argument(
        "--objective",
        choices=("idf1", "mota"),
        default="idf1",
        help="metric to maximise, mean over the train recordings (default: idf1)",
    )
    p.add_argument(
        "--aggregate",
        choices=("mean", "worst-group", "worst-recording", "constrained"),
        default="mean",
        help="a trial's value: the mean over the train recordings, or its smallest gain over the "
        "base among the groups of train recordings that share their other tags, e.g. one "
        "scene's seeds, or among the train recordings one by one; constrained: the mean, the best "
        "among trials that lower no such group (default: mean)",
    )
    p.add_argument(
        "--train-tag",
        default="train",
        metavar="TAG",
        help="tag of the training recordings (default: train)",
    )
    p.add_argument(
        "--test-tag",
        default="test",
        metavar="TAG",
        help="tag of the held-out recordings (default: test)",
    )
    p.add_argument("--seed", type=int, default=0, help="sampler seed (default: 0)")
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="S",
        help="stop starting new trials after S seconds of searching (default: no limit)",
    )
    _scale.add_common(p, "a manifest (or folders/files) of tagged recordings")


def validate(args) -> None:
    """The numeric options, checked before any work (fmcwtrack.cli)."""
    from ..errors import FmcwtrackError

    _scale.check_common(args)
    if not 1 <= args.trials <= 100_000:
        raise FmcwtrackError(f"--trials must be between 1 and 100000, got {args.trials}")
    if args.timeout is not None and not args.timeout > 0:
        raise FmcwtrackError(f"--timeout must be > 0, got {args.timeout}")


def run(args) -> int:
    from ..errors import FmcwtrackError
    from ..scale import engine
    from ..scale.recordings import with_tag
    from ..scale.space import load_space
    from ..scale.tune import run_tune

    table, _ = _scale.base_table(args)
    space = load_space(args.space)
    space.check(table)
    recs = _scale.recordings(args)
    train, test = with_tag(recs, args.train_tag), with_tag(recs, args.test_tag)
    if not train:
        raise FmcwtrackError(
            f"no recording is tagged '{args.train_tag}' (tags come from a manifest)"
        )
    overlap = {r.name for r in train} & {r.name for r in test}
    if overlap:
        raise FmcwtrackError(f"recording '{sorted(overlap)[0]}' is tagged both train and test")
    _scale.prepare_out(args.out)
    print(
        f"tuning on {len(train)} train recordings, {len(test)} test recordings, {args.trials} trials"
    )
    client = engine.open_client(args.scheduler, args.workers, args.quiet)
    try:
        s = run_tune(
            client,
            space,
            table,
            train,
            test,
            args.out,
            args.trials,
            args.objective,
            args.seed,
            args.gate,
            not args.quiet,
            args.timeout,
            args.aggregate,
            (args.train_tag, args.test_tag),
        )
    finally:
        engine.close_client(client)
    obj = args.objective
    base_note = " (the base parameters: no trial scored higher)" if s.get("best_is_base") else ""
    print(f"best trial {s['best_trial']} of {s['trials']}{base_note}: {s['best_params']}")
    for split in ("train", "test"):
        b, t = s[f"{split}_base_{obj}"], s[f"{split}_best_{obj}"]
        if b is not None and t is not None:
            print(f"  {split}: {obj.upper()} base {b:.4f} -> best {t:.4f} ({t - b:+.4f})")
    for split in ("train", "test"):
        w = s.get(f"{split}_worst_group_gain")
        if w is not None and len(s["by_group"][split]) > 1:
            print(
                f"  {split}: smallest {obj.upper()} gain over {len(s['by_group'][split])} groups {w:+.4f}"
            )
    print(f"wrote {args.out}/best.toml, {args.out}/report.md")
    return 0
