"""Errors a user can fix, and the command's exit statuses.

The CLI prints a :class:`UserError`'s one-line message and exits with ``EXIT_BAD_INPUT``.
"""

EXIT_OK = 0
"""The command did what was asked (for ``plan``: the path is feasible)."""
EXIT_BAD_INPUT = 2
"""Bad input (file, field, value, output location); nothing was written."""
EXIT_INFEASIBLE = 3
"""Planned, and the outputs were written, but the best path found is not feasible."""
EXIT_NO_ROUTE = 4
"""No collision-free route exists (start or goal walled in); the plan was still written."""
EXIT_INTERRUPTED = 130
"""Stopped by Ctrl-C or SIGTERM."""


class UserError(Exception):
    """Bad input from a user (file, field, value); ``str(err)`` is one line."""


def raise_if_interrupted(exc: BaseException) -> None:
    """Raise KeyboardInterrupt if ``exc`` was caused by one (anywhere down its chain).

    A Ctrl-C handled while numba's dispatcher runs reaches Python as ``SystemError: ...
    returned a result with an exception set`` (possibly nested), the KeyboardInterrupt
    at the bottom of ``__cause__``; code that stops on KeyboardInterrupt (``swarmpath
    bench``) would otherwise record a failed run and go on.
    """
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, KeyboardInterrupt):
            raise KeyboardInterrupt from None
        exc = exc.__cause__ or exc.__context__
        seen += 1
