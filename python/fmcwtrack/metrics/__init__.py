"""Evaluation metrics: the paper's CME, BBOR and F1, CLEAR-MOT, IDF1 and GOSPA."""
