"""Stoch 2 robot: description, simulator and driver node."""
