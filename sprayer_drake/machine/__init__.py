"""The machine: the SDF model in a plant (:mod:`.model`), the drive
(:mod:`.drive`), tire contact (:mod:`.contact`) and the single-tire test
rig (:mod:`.tire_rig`), which depends on the tire alone."""
