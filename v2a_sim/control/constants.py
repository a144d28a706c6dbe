"""Constants the controllers share with the engine, read from the catalogue (``assets/catalogue.json``).

The engine reads the same file (:mod:`engine.catalogue`), so a value here is never a copy: the
gripper, the push step and the workspace are what the symbolic plans were checked against.
"""
from __future__ import annotations

from engine import catalogue

_K = catalogue.load().constants

STEP = _K["push_step_m"]  # m: one move::<dir> step
PUSH_GAIN = float(_K["push_gain_m"])  # m: how much closer a push brings an object (engine's approach rule)
WS_X, WS_Y = tuple(_K["workspace_x_m"]), tuple(_K["workspace_y_m"])  # the hand point's workspace
FINGER_OPEN = _K["gripper_max_opening_m"]  # m: the fingers' opening when lowered to straddle
FINGER_HALF_OPEN = FINGER_OPEN / 2  # m: each finger's travel from the centre when open (set_fingers)
FINGER_SPAN = _K["gripper_grasp_width_m"]  # m: widest object the open fingers can straddle
MIN_SQUEEZE_H = _K["squeeze_min_height_m"]  # m: the pads need this much of an object's side
CLEARANCE = float(_K["gripper_clearance_m"])  # m: a neighbour nearer than this is a close one
IMPACT_MPS = float(_K["fragile_impact_mps"])  # m/s: a fragile object stopped faster than this breaks


def in_workspace(xy) -> bool:
    """The hand point ``xy`` lies in the engine's workspace."""
    return WS_X[0] <= xy[0] <= WS_X[1] and WS_Y[0] <= xy[1] <= WS_Y[1]
