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


def raise_interrupted(signum, frame) -> None:
    """A signal handler: SIGINT and SIGTERM become :class:`Interrupted`."""
    raise Interrupted(signum)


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
