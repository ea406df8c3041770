"""The package's one exception type for problems a user can cause."""


class InputError(ValueError):
    """Bad input: the message names the input and what is wrong with it (CLI exit 2)."""


class SolveError(RuntimeError):
    """The solver did not converge or verification disagrees (CLI exit 1)."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result
