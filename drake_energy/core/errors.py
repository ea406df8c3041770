"""The package's one exception type for problems a user can cause, and reading the files
users give (results, vehicles, scenes) with errors that name the file."""

from pathlib import Path


class InputError(ValueError):
    """Bad input: the message names the input and what is wrong with it (CLI exit 2)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C with something to say about what it stopped: ``note`` (the CLI's interrupt
    line ends with it), e.g. that the optimum exists and its verification was stopped."""

    def __init__(self, note: str):
        super().__init__(note)
        self.note = note


class InputTypeError(InputError, TypeError):
    """Bad input of the wrong type (``knots='101'``): an InputError, and a TypeError for
    Python callers."""


def not_a_file(path) -> str:
    """Why ``path``, which is not a file, cannot be read: "does not exist", or "is a folder,
    not a file" (a folder given where a file is expected was said not to exist)."""
    return "is a folder, not a file" if Path(path).is_dir() else "does not exist"


def read_document(path, what: str, parse, errors: tuple, language: str):
    """``parse`` of the text of the ``what`` file ``path`` ("result", "vehicle"), or an
    InputError saying that it does not exist or is not valid ``language``."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} file {p} {not_a_file(p)}")
    try:
        return parse(p.read_text())
    except (UnicodeDecodeError, *errors) as e:
        raise InputError(f"{what} file {p} is not valid {language}: {e}") from None
