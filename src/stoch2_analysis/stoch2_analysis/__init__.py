"""Stoch 2 analysis: bags, metrics, evaluation and the study."""
