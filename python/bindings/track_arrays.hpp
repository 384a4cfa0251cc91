// TrackFrame -> numpy arrays, shared by the tracker and the ego-motion pipeline bindings.
#pragma once

#include "common.hpp"
#include "fmcwtrack/track/track_frame.hpp"

namespace fmcwtrack::bindings {

// {"id", "status", "moving", "state" (m, 8), "covariance" (m, 8, 8), "world" (m, 2),
//  "amplitude", "age", "hits", "misses", "cluster"}: one row per live track.
py::dict track_arrays(const TrackFrame& frame);

}  // namespace fmcwtrack::bindings
