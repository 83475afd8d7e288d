<?xml version="1.0"?>
<package format="2">
  <name>sprayer</name>
  <version>0.1.0</version>
  <description>
    SDFormat models of a John Deere R4038-class self-propelled sprayer for
    sprayer_drake. Reach them as package://sprayer/...
  </description>
  <maintainer email="sprayer-drake@example.invalid">sprayer_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
