"""Exception classes of nullspace, one per kind of library error (``nullspace::ErrorKind``).

Every exception the package raises for bad input, a bad model, a numerical outcome or a file
problem is a :class:`NullspaceError`; each also derives from the builtin exception a Python
user would catch (``ValueError`` for bad arguments, ``OSError`` for files, ...). The message
is the library's.
"""


class NullspaceError(Exception):
    """Base class of every error raised by nullspace."""


class ArgumentError(NullspaceError, ValueError):
    """Bad input: a size, a non-finite number, an unknown name, a value out of its domain,
    an array of the wrong shape, or a ``Data`` made for another model."""


class ModelError(NullspaceError):
    """A model that is not a valid robot, or that the operation does not support."""


class NumericError(NullspaceError, ArithmeticError):
    """A numerical outcome that leaves no result: a singular mass matrix at this
    configuration, an overflow, a diverged simulation."""


class LoadError(NullspaceError):
    """A file that does not parse or does not follow its schema (the message names the file,
    line and column)."""


class IoError(NullspaceError, OSError):
    """A file that could not be read or written."""


__all__ = [
    "NullspaceError",
    "ArgumentError",
    "ModelError",
    "NumericError",
    "LoadError",
    "IoError",
]
