#include "fmcwtrack/ego/ego_params.hpp"

#include <cmath>

namespace fmcwtrack {

Status EgoTrackingParams::validate() const {
  if (filter_frame != FilterFrame::kWorld && filter_frame != FilterFrame::kRadar)
    return Status::invalid("filter_frame", "must be world or radar");
  if (!(moving_min_ego_speed_mps >= 0.0f))
    return Status::invalid("moving_min_ego_speed_mps", "must be >= 0");
  if (!std::isfinite(claim_margin_m))
    return Status::invalid("claim_margin_m", "must be finite (< 0: off)");
  MovingTrackFlags flags;
  MovingTrackFlags::Config c;
  c.max_tracks = 1;
  return flags.configure(c, moving);
}

Status EgoParams::validate() const {
  EgoMotionStage stage;
  EgoMotionStage::Config c;
  c.max_plots = 2;
  FMCWTRACK_RETURN_IF_ERROR(stage.configure(c, motion));
  return tracking.validate();
}

}  // namespace fmcwtrack
