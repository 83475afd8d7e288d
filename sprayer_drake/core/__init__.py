"""The bottom layer: errors, atomic files, data paths, names and the run
protocol's constants. Nothing here imports another layer."""
