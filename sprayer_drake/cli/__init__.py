"""The command line, ``sprayer-drake``: :func:`main` (:mod:`.main`) and one
module per command (:mod:`.simulate`, :mod:`.terrain`, :mod:`.study`)."""

from sprayer_drake.cli.main import main

__all__ = ["main"]
