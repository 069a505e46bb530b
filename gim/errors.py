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
