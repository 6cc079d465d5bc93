"""Command-line commands of this stage (see ``bench.cli``)."""

from __future__ import annotations

import argparse

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add this stage's commands to the ``cuebench`` parser."""
