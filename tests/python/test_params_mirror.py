"""fmcwtrack.params.mirror: the parameter dataclasses are the bound C++ structs, field for field
(same names, same defaults, the same values back in C++)."""

from __future__ import annotations

import dataclasses

import pytest

from fmcwtrack import _core, params
from fmcwtrack.cluster import ClusterParams
from fmcwtrack.detect import DetectParams
from fmcwtrack.ego import EgoParams
from fmcwtrack.errors import FmcwtrackError
from fmcwtrack.track import TrackParams

CASES = [
    (DetectParams, [_core.DetectorParams, _core.DetectorCapacity]),
    (ClusterParams, [_core.ClusterParams]),
    (TrackParams, [_core.TrackerParams, _core.TrackerCapacity]),
    (EgoParams, [_core.EgoParams]),
]


def _core_values(obj) -> dict:
    return {n: getattr(obj, n) for n in params.core_fields(type(obj))}


@pytest.mark.parametrize(("cls", "cores"), CASES, ids=lambda c: getattr(c, "__name__", ""))
def test_fields_are_the_cpp_fields_and_defaults_round_trip(cls, cores):
    names = [f.name for f in dataclasses.fields(cls)]
    bound = [n for c in cores for n in params.core_fields(c) if n != "diagnostics"]
    assert names == bound
    out = cls().to_core()
    out = out if isinstance(out, tuple) else (out,)
    by_type = {type(o): o for o in out}
    for core in cores:
        # The dataclass's defaults give back the C++ defaults exactly (float32 and double).
        got, want = _core_values(by_type[core]), _core_values(core())
        if core is _core.TrackerCapacity:
            got.pop("diagnostics"), want.pop("diagnostics")
        assert got == want


def test_float_defaults_are_the_decimals_of_the_source():
    # A float32 field shows the decimal the C++ source writes, a double keeps its value.
    assert ClusterParams().eps_m == float(str(ClusterParams().eps_m))
    assert TrackParams().w_distance == 0.3
    assert DetectParams().cfar_pfa == _core.DetectorParams().cfar_pfa


def test_aliases_are_accepted_once():
    @params.mirror(_core.ClusterParams)
    class Renamed:
        ALIASES = {"eps": "eps_m"}

    assert params.from_mapping(Renamed, {"eps": 1.5}, "[cluster]").eps_m == 1.5
    with pytest.raises(FmcwtrackError, match="same key"):
        params.from_mapping(Renamed, {"eps": 1.5, "eps_m": 2.0}, "[cluster]")
