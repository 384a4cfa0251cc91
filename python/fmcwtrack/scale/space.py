"""Parameter spaces for ``fmcwtrack sweep`` and ``fmcwtrack tune``.

A space file is TOML with the tables of a parameter file (``[detect]``, ``[cluster]``, ``[track]``,
``[ego]``). Each key is one dimension:

- a list, ``d_thres_m = [1.5, 2.0, 2.5]``: these values (a grid axis; a categorical choice for
  the tuner and the random search);
- a range, ``acceptance_gate = { low = 0.2, high = 0.6 }``, with optional ``log = true`` and
  ``step``: a uniform (or log-uniform) number; integers when ``low`` and ``high`` are integers.
  A grid needs ``step`` on every range.

Every value a space can produce is checked against the parameter classes before any work starts,
so a typo fails in one line naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import tomllib
from typing import Any

from ..errors import FmcwtrackError
from ..params import SECTIONS, toml_value


@dataclasses.dataclass(frozen=True)
class Dim:
    section: str
    key: str
    values: tuple | None = None
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    integer: bool = False

    @property
    def name(self) -> str:
        return f"{self.section}.{self.key}"

    def grid_values(self) -> list:
        if self.values is not None:
            return list(self.values)
        if self.step is None:
            raise FmcwtrackError(f"{self.name}: a grid needs a list of values or a range with step")
        n = int(math.floor((self.high - self.low) / self.step + 1e-9)) + 1
        vals = [self.low + i * self.step for i in range(n)]
        return [int(round(v)) for v in vals] if self.integer else [round(v, 12) for v in vals]

    def sample(self, rng) -> Any:
        if self.values is not None:
            return self.values[int(rng.integers(len(self.values)))]
        if self.step is not None:
            vals = self.grid_values()
            return vals[int(rng.integers(len(vals)))]
        if self.log:
            v = math.exp(rng.uniform(math.log(self.low), math.log(self.high)))
        else:
            v = rng.uniform(self.low, self.high)
        return int(round(v)) if self.integer else float(v)

    def suggest(self, trial) -> Any:
        if self.values is not None:
            return trial.suggest_categorical(self.name, list(self.values))
        if self.integer:
            return trial.suggest_int(
                self.name, int(self.low), int(self.high), step=int(self.step or 1), log=self.log
            )
        return trial.suggest_float(self.name, self.low, self.high, step=self.step, log=self.log)


def _dim(section: str, key: str, spec, where: str) -> Dim:
    if isinstance(spec, list):
        if not spec:
            raise FmcwtrackError(f"{where}: [{section}] {key}: an empty list of values")
        return Dim(section, key, values=tuple(spec))
    if isinstance(spec, dict):
        unknown = sorted(set(spec) - {"low", "high", "log", "step"})
        if unknown:
            raise FmcwtrackError(
                f"{where}: [{section}] {key}: unknown range key '{unknown[0]}' "
                "(known: low, high, log, step)"
            )
        if "low" not in spec or "high" not in spec:
            raise FmcwtrackError(f"{where}: [{section}] {key}: a range needs low and high")
        low, high = spec["low"], spec["high"]
        for name, v in (("low", low), ("high", high), ("step", spec.get("step", 1.0))):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise FmcwtrackError(
                    f"{where}: [{section}] {key}: {name} must be a finite number, got {v!r}"
                )
        if not low < high:
            raise FmcwtrackError(f"{where}: [{section}] {key}: low must be < high")
        log = spec.get("log", False)
        if not isinstance(log, bool):
            raise FmcwtrackError(f"{where}: [{section}] {key}: log must be true or false")
        if log and low <= 0:
            raise FmcwtrackError(f"{where}: [{section}] {key}: a log range needs low > 0")
        step = spec.get("step")
        if step is not None and not step > 0:
            raise FmcwtrackError(f"{where}: [{section}] {key}: step must be > 0")
        integer = isinstance(low, int) and isinstance(high, int) and isinstance(step or 1, int)
        return Dim(section, key, None, low, high, log, step, integer)
    raise FmcwtrackError(
        f"{where}: [{section}] {key}: expected a list of values or a range "
        f"{{ low = ..., high = ... }}, got {spec!r}"
    )


def params_digest(table: dict) -> str:
    """A hash of a parameter table (key order does not matter): the resume key of a config."""
    text = json.dumps(table, sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def validate_table(table: dict, where: str) -> None:
    """Builds every stage's parameters from ``table``: the same checks the commands make."""
    from ..cluster import ClusterParams
    from ..detect import DetectParams
    from ..ego import EgoParams
    from ..track import TrackParams

    for section, cls in (
        ("detect", DetectParams),
        ("cluster", ClusterParams),
        ("track", TrackParams),
        ("ego", EgoParams),
    ):
        if section in table:
            cls.from_mapping(table[section], f"{where}: [{section}]")


def with_overrides(base: dict, overrides: dict[str, Any]) -> dict:
    """``base`` (tables) with ``{"section.key": value}`` on top."""
    out = {k: dict(v) for k, v in base.items()}
    for name, value in overrides.items():
        section, key = name.split(".", 1)
        out.setdefault(section, {})[key] = value
    return out


@dataclasses.dataclass(frozen=True)
class Space:
    dims: tuple[Dim, ...]
    where: str = "space"

    def grid(self) -> list[dict[str, Any]]:
        axes = [d.grid_values() for d in self.dims]
        return [
            dict(zip([d.name for d in self.dims], combo, strict=True))
            for combo in itertools.product(*axes)
        ]

    def random(self, n: int, seed: int) -> list[dict[str, Any]]:
        import numpy as np

        rng = np.random.default_rng(seed)
        return [{d.name: d.sample(rng) for d in self.dims} for _ in range(n)]

    def suggest(self, trial) -> dict[str, Any]:
        return {d.name: d.suggest(trial) for d in self.dims}

    def current(self, base: dict) -> dict[str, Any]:
        """The value each dimension has in ``base`` or, absent there, the stage's default."""
        from ..cluster import ClusterParams
        from ..detect import DetectParams
        from ..ego import EgoParams
        from ..track import TrackParams

        classes = {
            "detect": DetectParams,
            "cluster": ClusterParams,
            "track": TrackParams,
            "ego": EgoParams,
        }
        out = {}
        for d in self.dims:
            if d.key in base.get(d.section, {}):
                out[d.name] = base[d.section][d.key]
            else:
                out[d.name] = getattr(classes[d.section].from_mapping({}), d.key)
        return out

    def check(self, base: dict) -> None:
        """Every value the space can take is a valid parameter (on top of ``base``)."""
        for d in self.dims:
            probe = list(d.values) if d.values is not None else [d.low, d.high]
            if d.integer:
                probe = [int(v) for v in probe]
            for v in probe:
                validate_table(with_overrides(base, {d.name: v}), self.where)


def load_space(path: str | os.PathLike) -> Space:
    where = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise FmcwtrackError(f"{where}: cannot read the space file: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise FmcwtrackError(f"{where}: malformed TOML: {e}") from None
    dims = []
    for section, table in data.items():
        if section not in SECTIONS:
            raise FmcwtrackError(
                f"{where}: unknown table [{section}] (known: {', '.join(SECTIONS)})"
            )
        if not isinstance(table, dict):
            raise FmcwtrackError(f"{where}: '{section}' must be a table [{section}]")
        for key, spec in table.items():
            dims.append(_dim(section, key, spec, where))
    if not dims:
        raise FmcwtrackError(f"{where}: the space has no dimension")
    return Space(tuple(dims), where)


def to_toml(table: dict, header: str = "") -> str:
    """A parameter file (``--params``) holding ``table``."""
    lines = [f"# {ln}" for ln in header.splitlines()] if header else []
    for section in SECTIONS:
        if section in table and table[section]:
            lines += ["", f"[{section}]"] if lines else [f"[{section}]"]
            lines += [f"{k} = {toml_value(v)}" for k, v in sorted(table[section].items())]
    return "\n".join(lines) + "\n"
