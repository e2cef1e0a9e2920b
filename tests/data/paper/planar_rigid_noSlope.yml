# The state context of planar_rigid_test3's evaluation: flat, rigid ground (SPEC section 2).
step hazard: 0.0
slope x: 0
slope y: 0
roughness: 0.1
