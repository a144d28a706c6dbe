"""The simulated twin as the controllers see it: the only layer that reads or writes MuJoCo state.

physics (``Physics``: model, data, control tick, named read-outs), setup (run-time model settings
and the id tables), contacts, vacuum (the suction pull), ik, kinematics (checks on a scratch copy
of the state), geometry (footprints, cavities, approach yaws read from the simulated state).
"""
