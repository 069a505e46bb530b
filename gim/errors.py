"""The one error type users see: bad input, reported as one line with exit code 2."""


class UserError(Exception):
    """A problem with what the user asked for (not a bug); the CLI prints it and exits 2."""
