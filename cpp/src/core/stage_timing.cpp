#include "fmcwtrack/core/stage_timing.hpp"

namespace fmcwtrack {

const char* stage_name(StageId id) noexcept {
  switch (id) {
    case StageId::kRangeFft:
      return "range_fft";
    case StageId::kDopplerFft:
      return "doppler_fft";
    case StageId::kCfar:
      return "cfar";
    case StageId::kAngle:
      return "angle";
    case StageId::kPooling:
      return "pooling";
    case StageId::kCluster:
      return "cluster";
    case StageId::kFeatures:
      return "features";
    case StageId::kPredict:
      return "predict";
    case StageId::kAssociate:
      return "associate";
    case StageId::kUpdate:
      return "update";
    case StageId::kManage:
      return "manage";
    case StageId::kDetection:
      return "detection";
    case StageId::kTracking:
      return "tracking";
    case StageId::kCount:
      break;
  }
  return "unknown";
}

}  // namespace fmcwtrack
