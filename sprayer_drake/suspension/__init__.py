"""Suspensions: the air-spring force law (:mod:`.air_spring`), the paper's
optimization subsystem (:mod:`.optimization`), the replay of a solved
cylinder-force plan (:mod:`.cylinder_replay`), the active suspension's
hydraulic cylinders (:mod:`.actuator`) and controllers
(:mod:`.active_control`), each with its config beside it; the
configurations built from them are the variants of :mod:`.variants`, one
module each behind one interface, chosen by name."""
