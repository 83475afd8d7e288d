"""``python -m sprayer_drake.cli``: the ``sprayer-drake`` command."""

from sprayer_drake.cli.main import entry

entry()
