"""The one error type users see: bad input, reported as one line with exit code 2."""


class UserError(Exception):
    """A problem with what the user asked for (not a bug); the CLI prints it and exits 2."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM during a run (a BaseException, so no ``except Exception`` swallows it): the CLI prints
    one line saying where the run resumes from and exits with 128 + the signal's number."""

    def __init__(self, signum: int, where: str = "") -> None:
        super().__init__(signum)
        self.signum = int(signum)
        self.where = where

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


#: the signals this process has raised as :class:`Interrupted`: Python swallows an exception raised inside a
#: finalizer (a ``__del__`` the garbage collector runs, such as a PyBullet client's disconnect at an env reset),
#: so a signal that lands there would be lost; the run loops call :func:`check_interrupted` at each block and
#: cycle, which raises it again
_pending: list[int] = []


def raise_interrupted(signum, frame) -> None:
    """A signal handler: SIGINT and SIGTERM become :class:`Interrupted` (and stay pending, see ``_pending``)."""
    _pending.append(int(signum))
    raise Interrupted(signum)


def check_interrupted() -> None:
    """Raise :class:`Interrupted` again for a signal whose first raise was swallowed (no-op without one)."""
    if _pending:
        raise Interrupted(_pending[0])


def clear_interrupted() -> None:
    """Forget the pending signals (a new command in the same process starts without them)."""
    _pending.clear()


def disk_full(exc: BaseException) -> str | None:
    """``"no space left on device writing FILE"`` when ``exc`` (or what caused it) is a full disk: an OSError with
    ENOSPC, or safetensors' error around one (its message carries the OS error code 28); else None."""
    import errno

    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, OSError) and exc.errno == errno.ENOSPC:
            return f"no space left on device writing {exc.filename or 'a record'}"
        text = str(exc)
        if type(exc).__name__ == "SafetensorError" and ("code: 28" in text or "StorageFull" in text):
            return "no space left on device writing a checkpoint's tensors"
        if "database or disk is full" in text:  # SQLite (the MLflow store) has no errno for it
            return "no space left on device writing the MLflow store"
        exc = exc.__cause__ or exc.__context__
    return None
