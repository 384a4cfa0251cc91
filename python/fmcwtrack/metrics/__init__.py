"""Evaluation metrics: the paper's CME, BBOR and F1, CLEAR-MOT, IDF1 and GOSPA."""

from __future__ import annotations

from .evaluate import (
    METRIC_KEYS,
    Evaluation,
    box_iou,
    evaluate,
    evaluate_detailed,
    format_table,
)
from .gospa import gospa_frame
from .matching import gated_assignment

__all__ = [
    "METRIC_KEYS",
    "Evaluation",
    "box_iou",
    "evaluate",
    "evaluate_detailed",
    "format_table",
    "gated_assignment",
    "gospa_frame",
]
