// The emit step: the frame's live tracks as TrackRecords (ordered by id, world positions from the
// radar pose), and TrackFrame's preallocation.
#pragma once

#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/motion.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"

namespace fmcwtrack {

// Writes every track of `tracks` to out->tracks (tracks.size() <= its capacity). With the motion
// states off (`motion_states` false) a record's motion is the moving flag's (moving or static),
// the same as a tracks.csv without a motion column reads.
void emit_tracks(const BoundedVector<Track>& tracks, const Pose2& pose, bool motion_states,
                 TrackFrame* out) noexcept;

}  // namespace fmcwtrack
