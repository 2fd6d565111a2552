"""User-facing errors: the CLI prints them as one line and exits with code 2."""


def one_line(text: str) -> str:
    """A message that stays on its line, whatever the user's input put in it (newlines, tabs)."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in str(text))


class TaskTuneError(Exception):
    """An error the user caused and can fix (bad file, bad value, bad option)."""

    def __init__(self, message: str = ""):
        super().__init__(one_line(message))


class TaskFileError(TaskTuneError):
    """A task file that cannot be read or does not validate; names the file and the field."""

    def __init__(self, source: str, field: str | None, message: str):
        self.source, self.field = source, field
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {message}")


class ParameterError(TaskTuneError):
    """A parameter value that is unknown or out of its bounds, given by the user."""
