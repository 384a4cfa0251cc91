"""Quality of the default clustering + tracking parameters on the point-level simulator
(fmcwtrack.eval.defaults; `--help` for the options).

    python3 tools/tune/evaluate_defaults.py [--quick] [--json OUT] [--seeds 1 2 3]
        [--scenes A crossing B ...] [--associator weighted_similarity|mahalanobis_gnn|both]
        [--set track.KEY=VALUE ...] [--set cluster.KEY=VALUE ...]
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))

from fmcwtrack.eval.defaults import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
