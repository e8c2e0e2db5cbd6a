"""Stoch 2 bound: kinematics, the controller contract, gaits and learning."""
