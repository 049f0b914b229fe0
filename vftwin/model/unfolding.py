"""Unfolding an object's faces into the plane of one face (breadth-first over adjacency).

Each face gets a rigid map from object-frame points on it to the base face's 2-D frame, so
straight lines on the net approximate distances along the surface (MODEL.md §5).
"""

from __future__ import annotations

import math
from collections import deque
from functools import lru_cache

import numpy as np

from vftwin.model.geometry import rotation_about, unit
from vftwin.model.objects import ObjectModel


def unfold(obj: ObjectModel, base: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """face id -> (R, t) with p_in_base_plane = R @ p + t, for every face reachable."""
    maps: dict[str, tuple[np.ndarray, np.ndarray]] = {base: (np.eye(3), np.zeros(3))}
    q = deque([base])
    while q:
        f = q.popleft()
        Rf, tf = maps[f]
        for n, (a, b) in obj.adjacency[f].items():
            if n in maps:
                continue
            e = unit(b - a)
            nf, nn = obj.faces[f].normal, obj.faces[n].normal
            ang = math.atan2(float(np.cross(nn, nf) @ e), float(nn @ nf))
            Re = rotation_about(e, ang)  # turns face n about the shared edge into f's plane
            R = Rf @ Re
            t = Rf @ (a - Re @ a) + tf
            maps[n] = (R, t)
            q.append(n)
    return maps


class Net:
    """The unfolded net about one base face, with 2-D (base face frame) coordinates."""

    def __init__(self, obj: ObjectModel, base: str) -> None:
        self.obj = obj
        self.base = obj.faces[base]
        self.maps = unfold(obj, base)

    def to_net(self, face: str, pts3: np.ndarray) -> np.ndarray:
        R, t = self.maps[face]
        return self.base.to_2d((np.asarray(pts3) @ R.T) + t)

    def face_polygon(self, face: str) -> np.ndarray:
        return self.to_net(face, self.obj.faces[face].vertices)


@lru_cache(maxsize=256)
def net(obj: ObjectModel, base: str) -> Net:
    return Net(obj, base)
