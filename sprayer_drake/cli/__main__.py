"""``python -m sprayer_drake.cli``: the ``sprayer-drake`` command."""

from sprayer_drake.cli.launch import entry

entry()
