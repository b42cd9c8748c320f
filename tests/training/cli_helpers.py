"""Helpers of the CLI tests: run `pam-envs` in this process, check its one-line errors, a live
pickle payload."""

import contextlib
import io

from pam_envs.training.cli import main


def cli(*args):
    """Run `pam-envs` in this process; (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as e:
            code = e.code
    return code, out.getvalue(), err.getvalue()


def one_error_line(code, err, *fragments):
    """Exit code 2 and exactly one stderr line `pam-envs: error: ...` holding every fragment."""
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("pam-envs: error: "), (code, err)
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


class Evil:
    """Unpickling this runs `exec`, which writes the marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return exec, (f"open({self.marker!r}, 'w').write('code ran')",)
