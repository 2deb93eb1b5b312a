"""One exception for bad input: the CLI prints its message on one line and exits 2."""


class UsageError(Exception):
    """A request shadelab refuses: bad numbers, unknown scene, unwritable output, missing library."""
