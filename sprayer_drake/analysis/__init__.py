"""Measuring runs: the metrics of a RunLog (:mod:`.metrics`), ISO 2631-1
comfort (:mod:`.comfort`) and the figures (:mod:`.figures`)."""
