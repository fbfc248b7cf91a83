"""Diagram factories: the arm station and the closed loops built on it."""
