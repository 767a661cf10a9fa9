"""Core commands: ``plan`` and ``demo`` (filled in by the pipeline)."""
