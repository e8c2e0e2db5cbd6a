"""Stoch 2 bound: kinematics, the controller contract, gaits and learning.

Importing the package registers the training env with gymnasium as Stoch2Bound-v0
(options as keyword arguments: ``gymnasium.make("Stoch2Bound-v0", v_des=1.5)``).
"""

try:
    from gymnasium.envs.registration import register, registry
except ImportError:  # a robot running only the policy node needs no gymnasium
    pass
else:
    if "Stoch2Bound-v0" not in registry:
        register(id="Stoch2Bound-v0", entry_point="stoch2_policy.env:Stoch2BoundEnv")
