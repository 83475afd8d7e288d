"""Results on disk: the layout of a run folder (:mod:`.store`), writing a
run's outputs and a study's metrics table (:mod:`.outputs`), and the
versions a run records (:mod:`.provenance`)."""
