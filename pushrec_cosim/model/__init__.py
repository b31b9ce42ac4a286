"""The virtual human (anthropometry, URDF, Pinocchio model, postures) and the environments."""
