"""Pose searches and kinematic checks: they read the state and a scratch copy of it, never move the arm.

descent (the empty hand's lowering checks), rim, tilt (leaning lowerings), lid (lid geometry and
reach), lever, placement (where a held part goes), held_rise, push_pose, push_way, tipping.
"""
