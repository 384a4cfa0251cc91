// EgoMotion lives in core/motion.hpp with the other motion helpers; this header includes it for
// the ego stages.
#pragma once

#include "fmcwtrack/core/motion.hpp"
