"""Studies: a named set of runs loaded from YAML (:mod:`.spec`, with
:mod:`.comparisons` and :mod:`.sweep`), run on local worker processes or
Dask (:mod:`.runner`, :mod:`.backends`, :mod:`.worker`,
:mod:`.progress`), and reported (:mod:`.report`)."""
