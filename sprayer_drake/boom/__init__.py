"""The booms: height sensing (:mod:`.sensors`), the height control
(:mod:`.control`) and their part of the diagram (:mod:`.assembly`)."""
