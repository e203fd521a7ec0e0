"""How a command ends: the kinds of failure a command raises, and the mapping of every failure
to its exit status and one line (2: a mistake in the input or a file-system error; 1: a
computation that gave no trustworthy result; 130 or the signal's status: interrupted)."""

from __future__ import annotations

import errno
import os
import sys
import warnings

from awesopt.cli.console import show_warning
from awesopt.errors import AwesoptWarning, InputError
from awesopt.runtime import Interrupted, interrupts_raise, say_stopped

#: The one line of a command that a signal stopped.
INTERRUPTED_LINE = "awesopt: interrupted; rerun the same command to resume"


class UsageError(Exception):
    """A mistake in the command line (reported without a traceback)."""


class SolveFailure(Exception):
    """A computation that ran but gave no trustworthy result (exit status 1)."""


#: What to do about a file-system error, by errno (the message names the path and the error).
FILE_SYSTEM_ADVICE = {
    errno.ENOSPC: "free some space, then rerun the same command to resume",
    errno.EDQUOT: "free some space, then rerun the same command to resume",
    errno.EROFS: "the file system is read-only: choose another --out",
    errno.EACCES: "make it writable or choose another --out",
    errno.EPERM: "make it writable or choose another --out",
    errno.ENOENT: "it was removed while awesopt ran: rerun the same command to resume",
}


def file_system_message(exc: OSError) -> str:
    """One line for a file-system error: the path, the error, what to do (a file awesopt
    refuses to read is not a reason to resume; a dangling link is not a removed file)."""
    from awesopt.files import NotARegularFile

    where = exc.filename if exc.filename is not None else "a file"
    advice = FILE_SYSTEM_ADVICE.get(exc.errno, "rerun the same command to resume")
    if isinstance(exc, NotARegularFile):
        advice = "move it out of the way, or point awesopt to another file or folder"
    elif exc.errno == errno.ENOENT and exc.filename is not None and os.path.islink(exc.filename):
        advice = (f"a symbolic link to {os.readlink(exc.filename)}, which does not exist: "
                  "remove the link or restore its target")
    return f"{where}: {exc.strerror or exc}; {advice}"


def run_command(parse) -> int:
    """Parse the command line (``parse()``) and run its command; map each kind of failure to
    its exit status and one line."""
    try:
        with interrupts_raise(), warnings.catch_warnings():
            args = parse()
            warnings.showwarning = show_warning
            warnings.simplefilter("always", AwesoptWarning)
            args.func(args)
    except (InputError, UsageError) as exc:
        print(f"awesopt: error: {exc}", file=sys.stderr)
        return 2
    except SolveFailure as exc:
        print(f"awesopt: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:                  # Interrupted (SIGINT, SIGTERM) included
        say_stopped(INTERRUPTED_LINE)
        return exc.exit_status if isinstance(exc, Interrupted) else 130
    except OSError as exc:                            # disk full, read-only, removed folder
        print(f"awesopt: error: {file_system_message(exc)}", file=sys.stderr)
        return 2
    return 0
