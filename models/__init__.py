"""Stage 4: the Stewart-platform motion base: geometry, kinematics, workspace, MJCF."""

__all__: list[str] = []
