"""Motion acceptance: scenes x seeds x {defaults, baseline} x {points, adc}
(fmcwtrack.eval.motion; `--help` for the options).

    python3 tools/tune/evaluate_motion.py [--scenes NAME ...] [--seeds 1 2 ...]
        [--level points|adc|both] [--frames N] [--jobs N] [--quick] [--json OUT]
        [--set track.KEY=VALUE ...] [--params FILE] [--preset NAME]
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))

from fmcwtrack.eval.motion import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
