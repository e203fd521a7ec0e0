"""The command line as a test drives it: its exit status and output, its one line of error."""

from awesopt.cli import main


def run(capsys, *argv):
    """Exit code, standard output and error of the command line, argparse errors included."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line(err: str) -> str:
    """The one line of a failure (warnings aside)."""
    lines = [line for line in err.strip().splitlines() if not line.startswith("awesopt: warning")]
    assert len(lines) == 1, err
    return lines[0]
