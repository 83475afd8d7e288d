# A user heightmap: the CSV next to this file (see sprayer_drake/terrain_files.py
# for the format). A 60 m x 12 m strip at 0.5 m spacing with a swale and a
# cross-slope, made up for the example notebook and the tests.
kind: heightmap
file: example_heightmap.csv
