"""The preconditions the hand primitives share, read from the simulated state, and the events they log.

Each check raises :class:`~v2a_sim.control.errors.PhysFail` with the code the engine gives the same
precondition; none moves the arm.
"""
from __future__ import annotations

from ..errors import FailCode, PhysFail


def lowered_empty(rig) -> int:
    """The object the empty, lowered hand stands at (grasp, press, open, measure by touch)."""
    if not rig.lowered():
        raise PhysFail(FailCode.ARM_UP, "the hand is at travel height; lower it next to the object first")
    if rig.held >= 0 and rig.held_now(rig.held):
        raise PhysFail(FailCode.GRIPPER_FULL, f"the gripper holds object {rig.held}")
    if rig.where < 0:
        raise PhysFail(FailCode.NO_OBJECT, "the hand is not next to an object")
    if ("shattered", rig.where) in rig.events:
        raise PhysFail(FailCode.SHATTERED, f"object {rig.where} is broken")
    return rig.where


def holding_up(rig) -> int:
    """The object held at travel height (shake, rotate, flip, weigh)."""
    if rig.held < 0 or not rig.held_now(rig.held):
        raise PhysFail(FailCode.GRIPPER_EMPTY, "nothing is held")
    if rig.lowered():
        raise PhysFail(FailCode.ARM_DOWN, "the held object is not raised")
    return rig.held


def check_held(rig, what: str) -> None:
    """After a motion with a held object: still held, else ``slip`` (and the hand is empty)."""
    if rig.held >= 0 and not rig.held_now(rig.held):
        lost = rig.held
        rig.held, rig.grip = -1, ""
        raise PhysFail(FailCode.SLIP, f"object {lost} slipped out of the gripper during {what}")


def shatter(rig, i: int, why: str) -> None:
    """Log that fragile object i broke (once)."""
    if ("shattered", i) not in rig.events:
        rig.events.append(("shattered", i))
        rig.notes.append(f"object {i} shattered ({why})")
