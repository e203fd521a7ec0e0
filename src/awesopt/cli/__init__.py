"""The command line, a thin layer over the public API: the parser (:mod:`~awesopt.cli.parser`),
the commands (:mod:`~awesopt.cli.commands`), what they print (:mod:`~awesopt.cli.console`) and
how each ends (:mod:`~awesopt.cli.exits`).

Every user mistake (bad configuration, bad option, unreadable file) prints one clear message and
exits with status 2, without a traceback.
"""

from __future__ import annotations

import os
import sys

from awesopt.cli.exits import INTERRUPTED_LINE, SolveFailure, UsageError, run_command
from awesopt.cli.parser import build_parser
from awesopt.runtime import abandoned, limit_blas_threads, stop_deadline

__all__ = ["SolveFailure", "UsageError", "build_parser", "entry", "main"]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``awesopt`` command."""
    limit_blas_threads()
    # from the first step: a Ctrl-C while the parser's imports load is one line too
    return run_command(lambda: build_parser().parse_args(argv))


def entry() -> None:
    """The ``awesopt`` command: :func:`main`, then the process's exit with its status. After an
    interrupt during a solver's build, which goes on in a helper thread, the process leaves at
    once (``os._exit``, its output flushed) instead of waiting seconds for the build or
    tearing the interpreter down under it. Whatever holds it, a stop signal ends the process
    within :data:`~awesopt.runtime.STOP_DEADLINE` seconds (:func:`~awesopt.runtime.stop_deadline`)."""
    with stop_deadline(INTERRUPTED_LINE):
        status = main()
    if abandoned():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    sys.exit(status)
