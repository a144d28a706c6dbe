"""The physical failure of a primitive: one exception, one closed set of codes.

A controller raises :class:`PhysFail` when the motion cannot be done or went wrong physically; the
rollout turns it into the step's verdict.  :class:`FailCode` values are the codes the verdicts carry
(``v2a compare`` compares them with the symbolic engine's error codes, so they are spelt alike).
"""
from __future__ import annotations

from enum import StrEnum


class FailCode(StrEnum):
    ALREADY_CLOSED = "already_closed"
    ALREADY_FILLED = "already_filled"
    ALREADY_OPEN = "already_open"
    ARM_DOWN = "arm_down"
    ARM_UP = "arm_up"
    BAD_MEASUREMENT = "bad_measurement"
    BLOCKED = "blocked"
    BUTTON_BLOCKED = "button_blocked"
    CRUSHED = "crushed"
    GRIPPER_EMPTY = "gripper_empty"
    GRIPPER_FULL = "gripper_full"
    IS_HELD = "is_held"
    LID_CLOSED = "lid_closed"
    LID_STUCK = "lid_stuck"
    NO_CONTACT = "no_contact"
    NO_GRIP = "no_grip"
    NO_LID = "no_lid"
    NO_OBJECT = "no_object"
    NOT_FILLABLE = "not_fillable"
    NOT_ON_TABLE = "not_on_table"
    NOT_POWERED = "not_powered"
    NOT_PRESSED = "not_pressed"
    NOT_SQUEEZABLE = "not_squeezable"
    NOT_UPRIGHT = "not_upright"
    OUT_OF_REACH = "out_of_reach"
    PUSH_FAILED = "push_failed"
    SHATTERED = "shattered"
    SLIP = "slip"
    SPILLED = "spilled"
    TIMEOUT = "timeout"
    TOUCHED = "touched"
    UNREACHABLE = "unreachable"
    UNSTABLE = "unstable"


class PhysFail(Exception):
    """A primitive failed physically: ``code`` (a :class:`FailCode`) and a message for the step record."""

    def __init__(self, code: FailCode, message: str):
        super().__init__(message)
        self.code, self.message = FailCode(code), message
