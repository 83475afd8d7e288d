"""Suspensions: the air-spring force law (:mod:`.air_spring`), the paper's
optimization subsystem (:mod:`.optimization`), the replay of a solved
cylinder-force plan (:mod:`.cylinder_replay`), each configuration behind
one interface and chosen by name in :mod:`.variants`."""
