"""The contact read-outs of :class:`~.physics.Physics` (mixed into it): which objects the arm touches,
what an object touches, each finger's normal and net press on an object, the suction cup's seal
margin, the arm's normal and tangential contact forces on an object.

They read the active contacts of ``data`` (``mj_contactForce`` only on the pairs that matter) through
the tables :func:`.setup.resolve_ids` builds.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from . import vacuum


class Contacts:
    """Contact read-outs by object index (a mixin: the ids and tables are the Physics' own)."""

    def contacts(self):
        """(geom1, geom2) arrays of the active contacts."""
        n = self.data.ncon
        if n == 0:
            e = np.zeros(0, dtype=np.int64)
            return e, e
        g = self.data.contact.geom[:n]
        return g[:, 0], g[:, 1]

    def arm_touches(self, data=None) -> set:
        """Objects any arm geom is in contact with (one table lookup over the active contacts).

        A contact counts when the solver makes it active (distance below its ``includemargin``): the
        suction cup's 4 mm gap makes MuJoCo list it up to 4 mm beyond its margin as an inactive contact
        (no force), and counted, a cup 5.3 mm off a lid's lever read as ``touched``.  The arm's other
        geoms have no gap, so for them (and a check's raised margins) nothing changes.

        ``data``: another MjData of this model (a scratch copy for kinematic checks after
        ``mj_fwdPosition``) instead of the simulation's.
        """
        d = self.data if data is None else data
        n = d.ncon
        if n == 0:
            return set()
        pair = self.arm_pair_l  # plain lists: cheaper than numpy on the few contacts right after mj_step
        geoms = d.contact.geom[:n].tolist()
        out = {pair[a][b] for a, b in geoms}
        out.discard(-1)
        if out:  # only then read which of them are active
            c = d.contact
            live = (c.dist[:n] < c.includemargin[:n]).tolist()
            out = {pair[a][b] for (a, b), on in zip(geoms, live) if on}
            out.discard(-1)
        return out

    def object_touches(self, i: int) -> set:
        """Other objects that object i's geoms touch (-2 for the table)."""
        g1, g2 = self.contacts()
        o1, o2 = self.owner[g1], self.owner[g2]
        out = set(int(k) for k in np.concatenate([o2[o1 == i], o1[o2 == i]]) if k != i and k >= 0)
        tab = ((o1 == i) & (g2 == self.table_geom)) | ((o2 == i) & (g1 == self.table_geom))
        if tab.any():
            out.add(-2)
        return out

    def pad_forces(self, i: int) -> tuple:
        """Normal force (N) of each finger (pad and finger body) on object i (0 without contact)."""
        n, out = self.data.ncon, [0.0, 0.0]
        if n == 0:
            return tuple(out)
        side, owner, f6, m, d = self._finger_side_l, self.owner_l, self._f6, self.model, self.data
        for c, (a, b) in enumerate(d.contact.geom[:n].tolist()):
            k = (side[a] if owner[b] == i else 0) + (side[b] if owner[a] == i else 0)
            if k:  # a finger geom against object i: only these need mj_contactForce
                mujoco.mj_contactForce(m, d, c, f6)
                out[k - 1] += abs(f6[0])
        return tuple(out)

    def press_forces(self, i: int) -> tuple:
        """Net force (N) each finger presses object i with: the magnitude of the vector sum of its
        contacts' forces (normal and friction, world axes).

        :meth:`pad_forces` adds the contacts' normal magnitudes, which reads what a pad carries
        when it meets one face; a pad that meets a convex-decomposed wall at two to four hull
        pieces (their facets at 45-90 deg to the squeeze) reads up to 2.5 times the actuator's
        force, though the finger can push the object no harder than its actuator and inertia."""
        d, m = self.data, self.model
        out = [np.zeros(3), np.zeros(3)]
        side, owner, f6 = self._finger_side_l, self.owner_l, self._f6
        for c, (a, b) in enumerate(d.contact.geom[:d.ncon].tolist()):
            if owner[b] == i and side[a]:
                k, sgn = side[a], 1.0  # contact frame's normal points from geom1 (the finger) to geom2
            elif owner[a] == i and side[b]:
                k, sgn = side[b], -1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, c, f6)
            out[k - 1] += sgn * (d.contact.frame[c].reshape(3, 3).T @ f6[:3])
        return tuple(float(np.linalg.norm(v)) for v in out)

    def cup_touches(self, i: int) -> bool:
        """The suction cup is within its sealing margin of object i."""
        body, _ = vacuum.touching(self.model, self.data)
        return body >= 0 and self.model.body_rootid[body] == self.model.body_rootid[self.body_of[i]]

    def contact_forces(self, i: int) -> np.ndarray:
        """Sum of (normal, tangential) contact forces between the arm and object i."""
        n, tot = self.data.ncon, np.zeros(2)
        if n == 0:
            return tot
        pair, f6, m, d = self.arm_pair_l, self._f6, self.model, self.data
        for c, (a, b) in enumerate(d.contact.geom[:n].tolist()):
            if pair[a][b] == i:
                mujoco.mj_contactForce(m, d, c, f6)
                tot += (abs(f6[0]), math.hypot(f6[1], f6[2]))
        return tot
