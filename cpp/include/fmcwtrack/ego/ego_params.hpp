// EgoParams: every tunable of the ego-motion area in one struct (the `[ego]` table of a
// parameter file): the per-frame stage (ego_motion.hpp) and what the pipeline does around the
// tracker for a moving radar (ego_tracking.hpp).
#pragma once

#include <cstdint>

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/moving_flag.hpp"

namespace fmcwtrack {

// Where the tracker's Kalman filter lives when the radar moves (ego_tracking.hpp explains).
enum class FilterFrame : std::uint8_t { kWorld = 0, kRadar = 1 };

struct EgoTrackingParams {
  // Where the tracker's filter lives for a moving radar: "world" or "radar".
  FilterFrame filter_frame = FilterFrame::kWorld;
  MovingTrackFlags::Params moving{};
  float moving_min_ego_speed_mps = 0.5f;  // slower radar: the tracker's own moving flag
  // Stage 2 of the plot classification: a plot that no track claims (DBSCAN noise, or a cluster
  // matched to no track) counts as moving when it lies within this distance of the box of a
  // confirmed moving track (radar frame, after the update); < 0 turns the rule off.
  float claim_margin_m = 0.5f;

  [[nodiscard]] Status validate() const;
};

struct EgoParams {
  EgoMotionStage::Params motion{};
  EgoTrackingParams tracking{};

  // Checks every field; the Status names the first bad one.
  [[nodiscard]] Status validate() const;
};

}  // namespace fmcwtrack
