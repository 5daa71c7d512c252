"""Running the CLI in-process from a test."""

import contextlib
import io

from ride_opt.cli import main


def run_cli(argv):
    """Run the CLI in-process: ``(exit code, stdout, stderr)``; an exception escaping main fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse usage errors
            code = exc.code
    return code, out.getvalue(), err.getvalue()
