"""Plots (matplotlib, Agg backend): pure functions of arrays that return a Figure."""
