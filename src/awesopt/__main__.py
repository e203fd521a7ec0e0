"""``python -m awesopt``: the ``awesopt`` command."""

from awesopt.cli import entry

entry()
