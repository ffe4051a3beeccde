"""Errors a user can fix: the CLI prints their one-line message and exits with status 2."""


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
