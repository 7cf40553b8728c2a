"""Figures of the results (matplotlib, Agg backend, written atomically)."""
