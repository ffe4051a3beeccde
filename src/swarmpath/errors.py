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

