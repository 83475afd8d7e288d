# An ISO 8608 class D field (a typical agricultural field), 300 m long: the
# terrain-length scaling benchmark uses it.
kind: iso8608
class: D
seed: 1
length_m: 300
width_m: 40
