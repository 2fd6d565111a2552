"""Task files: the schema a user writes and the loader that validates it (the bottom layer)."""
