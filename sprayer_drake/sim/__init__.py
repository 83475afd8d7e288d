"""Simulation: the diagram built in one place (:mod:`.diagram`), running it
(:mod:`.simulate`, with :mod:`.actions` done at given times) into a
RunLog (:mod:`.runlog`), 3-D replays
(:mod:`.replay`) and what the convergence studies say about a run's
numbers (:mod:`.numerics`)."""
