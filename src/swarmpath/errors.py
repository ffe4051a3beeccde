"""Errors a user can fix: the CLI prints their one-line message and exits with status 2."""


class UserError(Exception):
    """Bad input from a user (file, field, value); ``str(err)`` is one line."""
