"""The package's one exception type for problems a user can cause."""


class InputError(ValueError):
    """Bad input: the message names the input and what is wrong with it (CLI exit 2)."""
