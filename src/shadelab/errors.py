"""The exceptions the command line turns into exit statuses, and the one table of those statuses
(docs/user-guide.md, "Exit statuses", is this table; tests/test_exit_statuses.py holds the two
together)."""

import signal

OK = 0
FAIL = 1            # a verdict of fail: the command ran and measured, and the figures are under the bar
USAGE = 2           # UsageError: one `shadelab: error:` line, no file
STRICT = 3          # render --strict: the image is written, the request falls into a known failure mode
INTERNAL = 70       # EX_SOFTWARE (sysexits.h): a fault in shadelab itself, its traceback on stderr
SIGNALLED = 128     # + N for signal N, as a shell reports a process that signal N ended


def signalled(signum: int) -> int:
    """The exit status for signal `signum` (SIGINT 130, SIGPIPE 141, SIGTERM 143)."""
    return SIGNALLED + int(signum)


EVERY = "every command"
# (status, the commands that give it, what it means): the rows of the user guide's table, in order
EXIT_STATUSES = (
    (OK, EVERY, "done: what was asked is written or printed; for a command that judges, a pass"),
    (FAIL, "check", "the two renders' agreement is under a threshold (--min-within1, --min-within2, "
                    "--max-diff, --max-coverage-diff)"),
    (FAIL, "compare", "the images fail idiff's rule, or differ in size"),
    (FAIL, "exercise check", "the student's chunk fails a step: compile, samples or renders"),
    (FAIL, "doctor", "shadelab render does not work here: no road renders (the gl backend on EGL or OSMesa, "
                     "the numpy backend)"),
    (FAIL, "bench --sensitivity", "a reference test misses a change it is required to catch"),
    (FAIL, "playground --measure", "the page is under the bar against shadelab render"),
    (FAIL, "docs", "no page was built"),
    (USAGE, EVERY, "bad input: one `shadelab: error:` line on stderr, no file written"),
    (STRICT, "render --strict", "the image is written, and the request falls into a known failure mode "
                                "(its `shadelab: warning:` lines) or the render fell back to another road"),
    (STRICT, "doctor", "shadelab render works here only through a fallback (the gl backend on OSMesa, or the numpy "
                       "backend), with one warning line; the default, the gl backend on EGL, does not start"),
    (INTERNAL, EVERY, "a fault in shadelab itself: its traceback on stderr"),
    (signalled(signal.SIGINT), EVERY, "SIGINT: the temporaries removed, one `shadelab: interrupted by SIGINT` line"),
    (signalled(signal.SIGPIPE), EVERY, "stdout closed by its reader (`head` that has read enough): the command "
                                       "stops quietly"),
    (signalled(signal.SIGTERM), EVERY, "SIGTERM: the temporaries removed, one `shadelab: interrupted by SIGTERM` line"),
)


class UsageError(Exception):
    """A request shadelab refuses: bad numbers, unknown scene, unwritable output, missing library."""


class Terminated(BaseException):
    """SIGTERM or SIGINT arrived (shadelab.cli.main): unwinds like KeyboardInterrupt, so that every
    temporary file is removed on the way out; the process exits 128 + the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
