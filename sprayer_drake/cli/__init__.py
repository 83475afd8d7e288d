"""The command line, ``sprayer-drake``: ``main()`` in :mod:`.main` (import
it as ``from sprayer_drake.cli.main import main``: the package itself
imports nothing, so that the console script's launcher, :mod:`.launch`,
starts without loading Drake) and one module per command
(:mod:`.simulate`, :mod:`.terrain`, :mod:`.study`, :mod:`.calibrate`,
:mod:`.validate`).

The package's attribute ``main`` is the submodule :mod:`.main` once it
is imported, as Python binds every submodule; a lazy function of the same
name would be that module or the function depending on what was imported
first."""
