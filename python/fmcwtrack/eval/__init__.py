"""Evaluation on the simulator: tracking quality of the defaults (``defaults``), the
moving-radar acceptance numbers (``moving_radar``), the long soak run (``soak``), and the
paper's experiments and the comparison with another tracker's output (``experiments``,
``compare``). The metrics themselves are ``fmcwtrack.metrics``."""
