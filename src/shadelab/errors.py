"""One exception for bad input: the CLI prints its message on one line and exits 2."""


class UsageError(Exception):
    """A request shadelab refuses: bad numbers, unknown scene, unwritable output, missing library."""


class Terminated(BaseException):
    """SIGTERM or SIGINT arrived (shadelab.cli.main): unwinds like KeyboardInterrupt, so that every
    temporary file is removed on the way out; the process exits 128 + the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
