"""Controllers of the measuring primitives: ``measure::weight|stiffness|roughness|elasticity``.

- weight: held still in the air, |wrist force - empty-hand tare| / g, within 5 % of the simulated mass;
- stiffness: finger force against finger travel while squeezing (N/mm);
- roughness: tangential / normal contact force of a short fingertip slide on a flat patch of the top;
- elasticity: a fingertip press and its release, restitution = sqrt(work returned / work done).
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_HALF_OPEN
from ..errors import FailCode, PhysFail
from ..motion.guards import check_held, holding_up, lowered_empty, shatter
from ..poses.descent import CHECK_MARGIN
from ..registry import controller
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from ..twin.physics import G
from ..twin.setup import FINGER_CLOSE
from .grip import CRUSH_N, WEIGHT_TOL


@controller("measure")
def measure(rig, prop: str) -> dict:
    return MEASURES[prop](rig)


def weight(rig) -> dict:
    i = holding_up(rig)
    ph = rig.ph
    rig.tick(40, rig.allowed())
    f = _still_force(rig, 20) - rig.tare
    est, true = float(np.linalg.norm(f)) / G, ph.obj_mass(i)
    err = abs(est - true) / true
    check_held(rig, "weighing")
    rig.measurements[("weight", i)] = est
    if err > WEIGHT_TOL:
        raise PhysFail(FailCode.BAD_MEASUREMENT, f"weight read {est * 1000:.0f} g, true {true * 1000:.0f} g")
    rig.events.append(("measured", "weight", i))
    return {"grams": round(est * 1000, 1), "true_grams": round(true * 1000, 1)}


def _still_force(rig, ticks: int) -> np.ndarray:
    """The wrist force averaged over every physics step of ``ticks`` still ticks.  The pads' contact
    on a rim-held glass bowl rings at the 2 ms step's Nyquist rate, in phase with the 8 ms tick:
    read at tick ends, bowl1 weighed 302 g for 280 g (test-0003532); over every step 280 g."""
    ph, fs = rig.ph, []
    ph.probe = lambda: fs.append(ph.wrist_force())
    try:
        rig.tick(ticks, rig.allowed())
    finally:
        ph.probe = None
    return np.mean(fs, axis=0)


SQUEEZE_N = (3.0, 5.0, 7.0, 9.0, 11.0, 13.0)  # the squeeze's force steps (N per finger, under CRUSH_N)
SQUEEZE_TICKS, SQUEEZE_READ = 12, 6  # ticks to settle at each step, then ticks averaged


def stiffness(rig) -> dict:
    """Fingers close on the object in force steps; the least-squares slope of the mean pad force
    against the opening over the settled steps (N per mm of closing).  A single pair of samples
    taken while the fingers were still closing read noise of either sign (-9e4 to 8e3 N/mm)."""
    i = lowered_empty(rig)
    ph = rig.ph
    xs, fs = [], []
    for f in SQUEEZE_N:
        ph.set_fingers(FINGER_CLOSE, f)
        rig.tick(SQUEEZE_TICKS, rig.allowed(i))
        x, pf = [], []
        for _ in range(SQUEEZE_READ):
            rig.tick(1, rig.allowed(i))
            x.append(ph.finger_opening())
            pf.append(ph.pad_forces(i))
        pf = np.asarray(pf)
        if pf.min() > 0.2:
            xs.append(float(np.mean(x)))
            fs.append(float(pf.sum(axis=1).mean()) / 2.0)
    ph.set_fingers(FINGER_HALF_OPEN)
    rig.tick(15, rig.allowed(i))
    if len(xs) < 3:
        raise PhysFail(FailCode.NOT_SQUEEZABLE, f"the fingers met both sides of object {i} in fewer than 3 of "
                                          f"{len(SQUEEZE_N)} squeeze steps")
    slope = np.polyfit(np.asarray(xs) * 1000.0, np.asarray(fs), 1)[0]  # N per mm of opening
    return _record(rig, "stiffness", i, round(float(-slope), 3), "n_per_mm")


def _record(rig, prop, i, value, unit) -> dict:
    rig.measurements[(prop, i)] = value
    rig.events.append(("measured", prop, i))
    return {prop: value, "unit": unit}


def _touch_top(rig, i: int, depth: float) -> list:
    """Closed fingertip down onto the top of object i (at its centre), ``depth`` past first contact."""
    ph = rig.ph
    ph.set_fingers(0.0)
    c = ph.obj_pos(i)
    top = c[2] + ph.height[i]
    spot = _press_spot(rig, i)  # a flat patch of the top (ray cast), not a slot or a rim
    lo = max(c[2] + 0.004, top - 0.04)  # at most 4 cm below the expected top
    if spot is not None and spot[1] > top - 0.02:  # on the top, not a ledge low down
        c = np.array([spot[0][0], spot[0][1], c[2]])
        top = max(spot[1], c[2] + 0.002)
        lo = max(c[2] + 0.004, top - 0.04)
    elif ph.scene.objects[i].aff.container and not ph.scene.objects[i].aff.lid:
        lo = min(lo, max(geo.cavity(ph, i)[2] - 0.008, c[2]))  # open: down to its floor (a thin-bottomed bowl)
    rig.line([*ph.tcp_pos()[:2], top + 0.03], allowed=rig.allowed(i), step=0.06)
    yaw = press_yaw(rig, i, c, top + 0.03, lo)
    if yaw is not None and abs(yaw - rig.yaw) > 1e-6:
        rig.turn(yaw, allowed=rig.allowed(i), exact=True)
    rig.go([c[0], c[1], top + 0.03], allowed=rig.allowed(i))
    samples, z = [], top + 0.03
    touched = None
    for _ in range(60):  # 2 mm steps
        if z <= lo:
            break
        z -= 0.002
        rig.go([c[0], c[1], z], speed=0.1, allowed=rig.allowed(i), settle=1, tol=None)
        fn, ft = ph.contact_forces(i)
        if fn > 0.3 and touched is None:
            touched = z
        if touched is not None:
            samples.append((float(ph.tcp_pos()[2]), fn, ft))
            if z < touched - depth:
                break
    return samples


def press_yaw(rig, i: int, c, hi: float, lo: float):
    """The hand's yaw for the press at c: the current one when the way down (hi to lo, closed
    fingers) keeps the arm CHECK_MARGIN off the other objects, else the nearest of 15-degree turns
    that does (the rim grip's yaw pointed the 20 cm hand at a stand mixer beside a bowl, and the
    press down to the bowl's floor met it); None when none does."""
    for k in sorted(range(-6, 7), key=lambda k: (abs(k), k)):
        yaw = rig.yaw + k * math.pi / 12
        mat = ik_mod.down_mat(yaw)
        poses = [((c[0], c[1], z), mat) for z in (hi, (hi + lo) / 2, lo)]
        if path_hits(rig, poses, rig.allowed(i), fingers=0.0, margin=CHECK_MARGIN) == set():
            return yaw
    return None


def _press_spot(rig, i: int):
    """(xy, top height) where the fingertip presses i: where move::down lowered the hand, when the
    hand is still there and over i (that descent was checked clear of the neighbours: moving on to
    the patch nearest the centre put the hand body into a glass beside a chopping board, a soda can
    beside a knife), else the flat patch nearest i's centre; None when the top has none."""
    ph = rig.ph
    p = ph.tcp_pos()[:2]
    spot = rig.spot
    if spot is not None and spot[0] == i and float(np.linalg.norm(p - np.asarray(spot[1]))) < 0.01:
        k, z = geo.ray_down(ph, p)
        if k == i:
            return p, z
    return geo.flat_spot(ph, i, patch=0.012)


def roughness(rig) -> dict:
    i = lowered_empty(rig)
    ph = rig.ph
    samples = _touch_top(rig, i, 0.002)
    if not samples:
        raise PhysFail(FailCode.NO_CONTACT, f"the fingertip found no surface on object {i}")
    p = ph.tcp_pos()
    d = _slide_dir(rig, i, p, 0.025) * 0.025
    ratios, dz = [], 0.0
    for k in range(1, 11):  # force-guided: follow the surface down (a plate's dish, a slot's edge)
        for _ in range(6):
            rig.go(p + d * k / 10 + [0.0, 0.0, dz], speed=0.05, allowed=rig.allowed(i), settle=1, tol=None)
            fn, ft = ph.contact_forces(i)
            if fn > 0.3 or dz < -0.006:
                break
            dz -= 0.001
        if fn > 0.3:
            ratios.append(ft / fn)
    rig.line([*ph.tcp_pos()[:2], p[2] + 0.03], allowed=rig.allowed(i))
    if len(ratios) < 3:
        raise PhysFail(FailCode.NO_CONTACT, f"the fingertip lost contact with object {i} while sliding")
    # the tangential force builds up over the first centimetre (the contact's pre-slide
    # compliance): the friction ratio is read once it slides, over the last samples
    return _record(rig, "roughness", i, round(float(np.median(ratios[-4:])), 3), "friction_coefficient")


def _slide_dir(rig, i: int, p, length: float) -> np.ndarray:
    """The horizontal direction (of four) along which the top stays under the fingertip longest,
    among those whose far end the arm reaches (near the base a slide towards it may not be) and,
    of them, whose slide keeps the arm off the other objects."""
    ph = rig.ph
    yaw = ph.obj_yaw(i)
    mat = ik_mod.down_mat(rig.yaw)
    best, out = (-1, -1, -1), np.array([math.cos(yaw), math.sin(yaw), 0.0])
    for k in range(4):
        v = np.array([math.cos(yaw + k * math.pi / 2), math.sin(yaw + k * math.pi / 2), 0.0])
        hits = sum(geo.ray_down(ph, p[:2] + v[:2] * t)[0] == i for t in (0.005, 0.01, 0.015, 0.02))
        key = (int(rig.ik.solve(p + v * length, mat, rig.q).ok), int(_slide_clear(rig, i, p, v * length, mat)), hits)
        if key > best:
            best, out = key, v
    return out


def _slide_clear(rig, i: int, p, d, mat) -> bool:
    """The slide from p by d keeps the arm CHECK_MARGIN off every object but i (a knife's slide
    towards a soda can beside it put the hand's edge on the can)."""
    poses = [(p + d * t, mat) for t in (0.5, 1.0)]
    return path_hits(rig, poses, rig.allowed(i), fingers=0.0, margin=CHECK_MARGIN) == set()


def elasticity(rig) -> dict:
    i = lowered_empty(rig)
    ph = rig.ph
    samples = _touch_top(rig, i, 0.003)
    peak = max((s[1] for s in samples), default=0.0)
    if not samples:
        raise PhysFail(FailCode.NO_CONTACT, f"the fingertip found no surface on object {i}")
    if ph.scene.objects[i].aff.fragile and peak > CRUSH_N:
        shatter(rig, i, f"press force {peak:.0f} N")
        raise PhysFail(FailCode.CRUSHED, f"object {i} broke under a {peak:.0f} N press")
    back = []
    z0 = ph.tcp_pos()[2]
    for k in range(1, 6):
        rig.go([*ph.tcp_pos()[:2], z0 + 0.001 * k], speed=0.1, allowed=rig.allowed(i), settle=1, tol=None)
        back.append((float(ph.tcp_pos()[2]), *ph.contact_forces(i)))
    rig.line([*ph.tcp_pos()[:2], z0 + 0.03], allowed=rig.allowed(i))
    w_in = _work(samples)
    w_out = _work(back)
    e = math.sqrt(min(max(w_out / w_in, 0.0), 1.0)) if w_in > 1e-9 else 0.0
    return _record(rig, "elasticity", i, round(e, 3), "restitution")


def _work(samples) -> float:
    if len(samples) < 2:
        return 0.0
    z = np.array([s[0] for s in samples])
    f = np.array([s[1] for s in samples])
    return float(abs(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(z))))


MEASURES = {"weight": weight, "stiffness": stiffness, "roughness": roughness, "elasticity": elasticity}


