"""The bumpkit.Error hierarchy: one class per bumpkit ErrorCode.

Every error the library reports is raised as the class of its ErrorCode
(include/bumpkit/status.hpp), carrying the library's one-line message
"<what>: <file>: <cause>" (what the CLI prints after "bumpkit: error: ") and
its parts. `code` is the CLI's exit code for it.
"""


class Error(Exception):
    """Base of every bumpkit error. Attributes: message (the one line),
    code (the CLI's exit code), what, file, cause (the message's parts)."""

    exit_code = 5

    def __init__(self, message, code=None, what="", file="", cause=""):
        super().__init__(message)
        self.message = message
        self.code = type(self).exit_code if code is None else code
        self.what = what
        self.file = file
        self.cause = cause


class UsageError(Error, ValueError):
    """Bad arguments or combinations (exit code 2): a wrong dtype, shape,
    empty array, unknown enum spelling, out-of-range option."""

    exit_code = 2


class InputError(Error, ValueError):
    """An input is missing, unreadable or has bad content, e.g. NaN heights
    without nan_as; also out of memory (exit code 3)."""

    exit_code = 3


class OutputError(Error, OSError):
    """An output cannot be written (exit code 4)."""

    exit_code = 4

    def __init__(self, message, code=None, what="", file="", cause=""):
        Error.__init__(self, message, code, what, file, cause)

    def __str__(self):
        return self.message


class InternalError(Error, RuntimeError):
    """A bug or an unexpected library failure (exit code 5)."""

    exit_code = 5


__all__ = ["Error", "UsageError", "InputError", "OutputError", "InternalError"]
