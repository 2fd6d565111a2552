"""The `tasktune` command line (app.py), one module per command group."""

from .app import app

__all__ = ["app"]
