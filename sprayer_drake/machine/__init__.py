"""The machine: the SDF model in a plant and the plant's default settings
(:mod:`.model`), the drive and its config (:mod:`.drive`), tire contact
(:mod:`.contact`), the single-tire test rig (:mod:`.tire_rig`), which
depends on the tire alone, and the reduced ride model taken from the
plant (:mod:`.ride_model`)."""
