"""``python -m awesopt.cli``: the ``awesopt`` command."""

from awesopt.cli import entry

entry()
