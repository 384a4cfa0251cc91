// The weighted feature similarity between a track's predicted features and a cluster, eqs. (2)-(7):
//   Sim = w1 S_dis + w2 S_vel + w3 S_area + w4 S_overlap + w5 S_amp,   sum(w) = 1, w >= 0.
// S_dis     = 1 - |P1 - P2| / d_thres                                 (3)
// S_vel     = 1 - |Vr1 - Vr2| / V_thres                               (4)
// S_area    = 1 - |S1 - S2| / Area_thres                              (5)
// S_overlap = IoU of the two bounding boxes                           (6)
// Contained views (containment_weight c in [0, 1], 0 = the paper): with C = |A n B| / min(|A|,|B|)
// (1 when the smaller box lies inside the larger), S_area <- (1-c) S_area + c C and
// S_overlap <- (1-c) IoU + c C. An extended object seen from one side shows a part of itself
// (a car's front face) that lies inside the box of a fuller view; IoU and the area difference
// score that pair as dissimilar although both views agree. Only when the larger of the two boxes
// has an area >= containment_min_area_m2 (extended objects; small ones keep the paper's terms).
// S_amp     = 1 - |A1 - A2| / max(A1, A2)                             (7)
// Every term is clipped to [0, 1], so Sim is in [0, 1] even when a difference exceeds its
// threshold (the paper states the range but not the clipping). Eq. (7) divides by an amplitude in
// dB, which may be <= 0: then S_amp is 1 when the two are equal and 0 otherwise.
#pragma once

#include "fmcwtrack/cluster/features.hpp"

namespace fmcwtrack {

struct SimilarityParams {
  float w_distance = 0.30f;   // w1
  float w_velocity = 0.30f;   // w2
  float w_area = 0.10f;       // w3
  float w_overlap = 0.15f;    // w4
  float w_amplitude = 0.15f;  // w5
  float d_thres_m = 2.5f;
  float v_thres_mps = 1.5f;
  float area_thres_m2 = 8.0f;
  float containment_weight = 0.0f;       // c, in [0, 1]
  float containment_min_area_m2 = 0.0f;  // ... only when the larger box is at least this big
};

struct SimilarityTerms {
  float distance = 0.0f;
  float velocity = 0.0f;
  float area = 0.0f;
  float overlap = 0.0f;
  float amplitude = 0.0f;
  float total = 0.0f;  // eq. (2)
};

// IoU of two axis-aligned boxes; 0 when the union is empty.
float box_iou(const ClusterFeatures& a, const ClusterFeatures& b) noexcept;

// Containment |A n B| / min(|A|, |B|) of two axis-aligned boxes; 0 when either box is empty.
float box_containment(const ClusterFeatures& a, const ClusterFeatures& b) noexcept;

// Eqs. (2)-(7) between `predicted` (a track's predicted feature vector) and `cluster`.
SimilarityTerms similarity(const ClusterFeatures& predicted, const ClusterFeatures& cluster,
                           const SimilarityParams& p) noexcept;

}  // namespace fmcwtrack
