"""The Panda-style arm: names, limits and the home pose of ``assets/panda.xml``.

Controllers address the arm only through these names:
7 position-controlled joints ``joint1..7`` (actuators ``actuator1..7``), a
force-limited parallel gripper (slide joints ``finger_joint1/2``, position
actuators ``finger_left``/``finger_right``, 0..0.04 m each, so 0..0.08 m
opening; force limit +-70 N each, change ``model.actuator_forcerange`` for a
soft grip), a retractable suction cup (``suction_slide`` driven by
``suction_extend``, 0..0.06 m; the vacuum pull itself is
:func:`v2a_sim.sim.suction.apply`, called before each step),
and a wrist force-torque sensor (``wrist_force``, ``wrist_torque`` at
``ft_site`` on the hand: they read the load of hand, fingers and payload).
Sites: ``tcp`` (between the fingertip pads), ``ft_site``, ``suction_site``.
"""
from __future__ import annotations

import numpy as np

from engine.assets import asset

JOINTS = tuple(f"joint{i}" for i in range(1, 8))
ACTUATORS = tuple(f"actuator{i}" for i in range(1, 8))
FINGER_JOINTS = ("finger_joint1", "finger_joint2")
FINGER_ACTUATORS = ("finger_left", "finger_right")
SUCTION_JOINT, SUCTION_EXTEND = "suction_slide", "suction_extend"
SITES = {"tcp": "tcp", "ft": "ft_site", "suction": "suction_site"}
SENSORS = ("wrist_force", "wrist_torque", "tcp_pos", "tcp_quat")
ARM_BODIES = ("link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7",
              "hand", "left_finger", "right_finger", "suction_cup")
# Home: forearm level, hand pointing down over the table centre (tcp about x 0.55, z 0.52).
HOME_ARM = np.array([0.0, 0.0, 0.0, -1.5708, 0.0, 1.5708, -0.7854])
HOME_FINGERS = np.array([0.04, 0.04])
HOME_SUCTION = 0.0
JOINT_LIMITS = np.array([[-2.8973, 2.8973], [-1.7628, 1.7628], [-2.8973, 2.8973],
                         [-3.0718, -0.0698], [-2.8973, 2.8973], [-0.0175, 3.7525],
                         [-2.8973, 2.8973]])
FINGER_FORCE_N = 70.0
MAX_OPENING_M = 0.08


def home_qpos() -> np.ndarray:
    """The arm's share of qpos at home, in model order (7 joints, 2 fingers, suction)."""
    return np.concatenate([HOME_ARM, HOME_FINGERS, [HOME_SUCTION]])


def home_ctrl() -> np.ndarray:
    """Controls that hold the home pose (7 joints, 2 fingers, suction cup retracted)."""
    return np.concatenate([HOME_ARM, HOME_FINGERS, [HOME_SUCTION]])


def load_spec():
    """A fresh MjSpec of the arm alone (with its defaults, sensors and actuators)."""
    import mujoco
    return mujoco.MjSpec.from_file(str(asset("panda.xml")))
