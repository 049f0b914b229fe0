"""The state lattice: on every grasp, the values `d_left`, `d_right` and the pad height live on
a grid of the resolution step, and every primitive that lands on a new grasp snaps onto it.

Why: a rotation shifts `d` by the new face's length. On an object whose lengths are not
multiples of the resolution (an octagon, a scanned box) each rotation would put the state on
a new, shifted grid and the reachable set would never close. With one grid per grasp the
reachable set is finite and as small as on the paper's boxes, whatever the object.

Each grasp's grid is fixed by an *anchor* `(d_left, d_right, t)` (t = the pad centre's height
along the hand normal in the object frame, `t_centre + z`; rotations keep it): grid values are
`anchor + k * resolution`.

* The start grasp is anchored at the start state (a measured, off-grid start works as it is).
* Grasps reached from it by rotations (breadth-first, ccw before cw) take the anchor the
  rotation transports exactly (the model's landing rule: `d_left + l`, `d_right - l` in the
  reference, the rolling shift in the physics model; same t; GraspSpace.rotation_d_shift),
  so on the paper's objects (all lengths multiples of 5 mm) nothing is ever snapped.
* Any other belt of grasps (reached by a pivot or a plugin primitive) has its root grasp (the
  least by face id and distal direction) anchored at its face's edges, `d` counted in steps
  from the proximal edge and the pad height in steps above the table, and the rest of the
  belt transported from it the same way. So rotations never snap the pad height.

`snap(state)` moves each value to the nearest grid value of its grasp (at most half a step,
ties upward) and returns the snap. Slides and moves step along the grid through it too, so a
grid point has one float value whichever path reaches it.
A state nothing may follow (a pivot under `nothing_after_pivot`) is not snapped: it is never
expanded, so it cannot open a new grid, and the plan file's polygon is the model's.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from vftwin.model.grasp import MEMO_MAX, GraspSpace, GraspState, rnd


@dataclass(frozen=True, slots=True)
class Snap:
    """What the lattice moved each value by (metres); all 0.0 when nothing."""

    d_left: float = 0.0
    d_right: float = 0.0
    z: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {"d_left": rnd(self.d_left), "d_right": rnd(self.d_right), "z": rnd(self.z)}

    @property
    def size(self) -> float:
        return max(abs(self.d_left), abs(self.d_right), abs(self.z))


NO_SNAP = Snap()


_GRID: dict[tuple[float, float, float], float] = {}  # _grid's answers (a pure function)


def _grid(x: float, anchor: float, res: float) -> float:
    """The grid value nearest x (ties upward), rounded like every state value: one float
    per grid point, so equal states reached along different paths hash equal."""
    key = (x, anchor, res)
    g = _GRID.get(key)
    if g is None:
        if len(_GRID) >= MEMO_MAX:
            _GRID.clear()
        k = math.floor(round((x - anchor) / res, 4) + 0.5)
        g = _GRID[key] = rnd(anchor + k * res)
    return g


class Lattice:
    """One grid per grasp, anchored at the start state, transported by rotations."""

    def __init__(self, space: GraspSpace, resolution: float, start: GraspState,
                 rolling: bool = False) -> None:
        self.space = space
        self.rolling = rolling  # the rotation landing rule (GraspSpace.rotation_d_shift)
        self.res = resolution
        self.start = start
        g0 = space.grasps[start.grasp]
        self.anchors: dict[int, tuple[float, float, float]] = {
            start.grasp: (start.d_left, start.d_right, g0.t_centre + start.z)
        }
        self._propagate(start.grasp)

    def key(self) -> tuple:
        """What this lattice depends on besides the object, hand and resolution: the start
        grasp and its anchor modulo the step (equal keys, equal grids everywhere)."""
        a = self.anchors[self.start.grasp]
        return (self.start.grasp, self.res, self.rolling) + tuple(
            round(x / self.res % 1.0, 6) % 1.0 for x in a)

    def _component(self, gid: int) -> list[int]:
        """The grasps rotations reach from `gid` (either way), breadth-first."""
        seen, q = [gid], deque([gid])
        while q:
            g = q.popleft()
            for ccw in (True, False):
                r = self.space.rotation(g, ccw)
                if r is not None and r[0] not in seen:
                    seen.append(r[0])
                    q.append(r[0])
        return seen

    def _propagate(self, gid: int) -> None:
        """Anchor every grasp rotations reach from `gid` (anchored) by exact transport."""
        q = deque([gid])
        while q:
            g = q.popleft()
            adl, adr, at = self.anchors[g]
            for ccw in (True, False):
                r = self.space.rotation(g, ccw)
                if r is None or r[0] in self.anchors:
                    continue
                sh = self.space.rotation_d_shift(g, ccw, self.rolling)
                assert sh is not None  # a rotation exists
                self.anchors[r[0]] = (adl + sh[0], adr + sh[1], at)
                q.append(r[0])

    def anchor(self, gid: int) -> tuple[float, float, float]:
        """(d_left, d_right, t) anchor of a grasp's grid."""
        a = self.anchors.get(gid)
        if a is None:
            # a belt the start does not reach by rotations: its root (the same whatever order
            # the search meets it in) is counted from its face's edges, the rest transported
            comp = self._component(gid)
            sp = self.space
            root = min(
                comp,
                key=lambda k: (sp.grasps[k].left_face, tuple(round(float(x), 6)
                                                              for x in sp.grasps[k].distal)),
            )
            self.anchors[root] = (0.0, 0.0, sp.grasps[root].t_min)
            self._propagate(root)
            a = self.anchors[gid]
        return a

    def snap(self, s: GraspState) -> tuple[GraspState, Snap]:
        """The nearest state on the grid of its grasp, and what moved (at most res/2 each)."""
        adl, adr, at = self.anchor(s.grasp)
        tc = self.space.grasps[s.grasp].t_centre
        dl = _grid(s.d_left, adl, self.res)
        dr = _grid(s.d_right, adr, self.res)
        z = rnd(_grid(tc + s.z, at, self.res) - tc)
        if dl == s.d_left and dr == s.d_right and z == s.z:
            return s, NO_SNAP
        return GraspState(s.grasp, dl, dr, z), Snap(dl - s.d_left, dr - s.d_right, z - s.z)

    def step(self, s: GraspState, which: str, k: int) -> GraspState:
        """`s` with one value (d_left, d_right or z) moved k grid steps: slides and moves."""
        adl, adr, at = self.anchor(s.grasp)
        res = self.res
        if which == "d_left":
            return GraspState(s.grasp, _grid(s.d_left + k * res, adl, res), s.d_right, s.z)
        if which == "d_right":
            return GraspState(s.grasp, s.d_left, _grid(s.d_right + k * res, adr, res), s.z)
        tc = self.space.grasps[s.grasp].t_centre
        return GraspState(
            s.grasp, s.d_left, s.d_right, rnd(_grid(tc + s.z + k * res, at, res) - tc)
        )

    def values(self, gid: int, which: str, lo: float, hi: float) -> list[float]:
        """Grid values of `d_left`, `d_right` or `t` of a grasp within [lo, hi], ascending."""
        a = self.anchor(gid)[("d_left", "d_right", "t").index(which)]
        k0 = math.ceil((lo - a) / self.res - 1e-6)
        k1 = math.floor((hi - a) / self.res + 1e-6)
        return [rnd(a + k * self.res) for k in range(k0, k1 + 1)]

    def rotation_shift(self, gid: int, ccw: bool) -> tuple[int, float, float] | None:
        """(new grasp, d_left shift, d_right shift) of a rotation from any grid state of `gid`,
        snap included: the same for every state on the grid."""
        r = self.space.rotation(gid, ccw)
        sh = self.space.rotation_d_shift(gid, ccw, self.rolling)
        if r is None or sh is None:
            return None
        adl, adr, _ = self.anchor(gid)
        ndl, ndr, _ = self.anchor(r[0])
        return (
            r[0],
            _grid(adl + sh[0], ndl, self.res) - adl,
            _grid(adr + sh[1], ndr, self.res) - adr,
        )
