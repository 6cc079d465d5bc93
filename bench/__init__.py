"""Stage 5: the MuJoCo test bench, fault scenarios, and the integrated design."""

__all__: list[str] = []
