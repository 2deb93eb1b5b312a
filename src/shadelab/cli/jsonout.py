"""--json: exactly one JSON object on stdout, on every path (docs/user-guide.md, "Exit statuses").

While a command line that holds --json runs, stdout is held and the `shadelab: warning:` lines
are gathered (they still reach stderr as they are written). Once main() knows the exit status,
answer() prints one object: the command's own, with "status" and "warnings" added; or, after
an error, an interrupt or a fault, {"status", "error", "warnings"}. A command with --json prints
its one object on stdout and nothing else there; output that is not one object is a fault
(exit 70), and its text goes to stderr so that nothing is lost.
"""

from __future__ import annotations

import io
import json
import sys

from shadelab.errors import INTERNAL

WARNING = "shadelab: warning: "


def asked(argv: list[str]) -> bool:
    """Whether the command line asks for --json (argparse also takes an abbreviation such as --js),
    read before parsing, so that a command line argparse refuses is answered in JSON too."""
    words = argv[:argv.index("--")] if "--" in argv else argv
    return any(len(w) >= 3 and "--json".startswith(w) for w in words)


class _Gathered:
    """stderr, written through as before, with a copy of the text kept."""

    def __init__(self, stream):
        self._stream = stream
        self.text: list[str] = []

    def write(self, s: str) -> int:
        self.text.append(s)
        return self._stream.write(s)

    def __getattr__(self, name):      # flush, fileno, isatty, encoding: the stream's own
        return getattr(self._stream, name)


class Held:
    """stdout held and stderr gathered from here until answer() or release()."""

    def __init__(self):
        self._stdout, self._stderr = sys.stdout, sys.stderr
        self._held = io.StringIO()
        self._gathered = _Gathered(sys.stderr)
        self.active = True
        sys.stdout, sys.stderr = self._held, self._gathered

    def release(self) -> str:
        """Put the streams back; the text held from stdout."""
        if self.active:
            sys.stdout, sys.stderr = self._stdout, self._stderr
            self.active = False
        return self._held.getvalue()

    def warnings(self) -> list[str]:
        """The text of each `shadelab: warning:` line written so far."""
        lines = "".join(self._gathered.text).splitlines()
        return [line.removeprefix(WARNING) for line in lines if line.startswith(WARNING)]

    def answer(self, status: int, error: str | None = None) -> int:
        """Print the one object and return the exit status (INTERNAL when the command's own output
        was not one JSON object)."""
        warnings = self.warnings()
        text = self.release()
        result = None
        if error is None:
            try:
                result = json.loads(text)
            except ValueError:
                pass
            if not isinstance(result, dict):
                status, error = INTERNAL, "internal error: the command's output on stdout is not one JSON object"
                print(f"shadelab: error: {error}", file=sys.stderr)
        if error is not None:
            if text.strip():                 # whatever the command printed before it ended
                sys.stderr.write(text if text.endswith("\n") else text + "\n")
            result = {"error": error}
        out = {"status": status, **result}
        out.update(status=status, warnings=warnings)     # the command's own keys never hide these two
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
        sys.stdout.flush()
        return status
