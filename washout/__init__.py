"""Stages 2 and 3: the classical washout, its tuning, trajectories and the envelope."""

__all__: list[str] = []
