"""The command line, ``sprayer-drake``: :func:`main` (:mod:`.main`) and one
module per command (:mod:`.simulate`, :mod:`.terrain`, :mod:`.study`);
the console script starts in :mod:`.launch`."""

__all__ = ["main"]


def __getattr__(name: str):
    # on first use, so that importing the launcher does not load Drake
    if name == "main":
        from sprayer_drake.cli.main import main

        return main
    raise AttributeError(
        f"module 'sprayer_drake.cli' has no attribute {name!r}"
    )
