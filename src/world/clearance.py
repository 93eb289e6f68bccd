"""The clearance ahead: how far the body can travel along its heading before it touches a wall.

A circle of radius r whose centre moves from p along the unit heading d touches the segment [a, b]
when the centre enters the segment's *capsule*, the points within r of it: the band of half-width r
along the segment, entered through its side line, or one of the two end disks. With e the unit
vector along the wall, n its normal, q = p - a, h = <q, n> and s = <q, e>, the band is entered at

    t = (sign(h) r - h) / <d, n>,   if t >= 0 and s + t <d, e> lies in [0, |b - a|],

and an end disk of centre c, with m = p - c, at t = -<m, d> - sqrt(<m, d>^2 - |m|^2 + r^2).
A body already in contact (inside the capsule, as a walk's pose in contact lies by up to the
solver's slop) has clearance 0 when it heads into the wall and is not held back by that wall when it
heads along or away from it. The clearance is the smallest t over every wall, visible or not; with
sticky walls a move of v covers exactly min(v, clearance) (:mod:`src.world.physics`).

Numpy only, vectorised over poses and walls (the same contact as
:func:`src.world.physics.sweep_contact`, which the sticky body steps with).
"""
from __future__ import annotations

import numpy as np

from .rooms import as_room


def clearance_ahead(room, poses, radius: float) -> np.ndarray:
    """(T,) the clearance ahead (px) of a body of ``radius`` at each of ``poses`` (T, 3) in ``room``
    (see the module docstring); ``inf`` where its heading meets no wall."""
    room = as_room(room)
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    seg = room.segments()                                   # (W, 2, 2)
    a, b = seg[:, 0], seg[:, 1]                             # (W, 2)
    length = np.linalg.norm(b - a, axis=1)                  # (W,)
    e = (b - a) / length[:, None]                           # (W, 2) along each wall
    nrm = np.stack([-e[:, 1], e[:, 0]], axis=1)             # (W, 2) its normal
    d = np.stack([np.cos(p[:, 2]), np.sin(p[:, 2])], axis=1)  # (T, 2) headings
    q = p[:, None, :2] - a[None]                            # (T, W, 2)
    h = (q * nrm[None]).sum(-1)                             # (T, W) signed distance to each wall's line
    s = (q * e[None]).sum(-1)                               # (T, W) position along it
    dn, de = d @ nrm.T, d @ e.T                             # (T, W)
    r = float(radius)
    side = np.where(h >= 0, 1.0, -1.0)
    inf = np.full(h.shape, np.inf)
    # the band: entered through the side line the centre is on
    with np.errstate(divide="ignore", invalid="ignore"):
        t_band = (side * r - h) / dn
    entry = s + t_band * de
    band = np.where((np.abs(h) > r) & (t_band >= 0) & (entry >= 0) & (entry <= length), t_band, inf)
    in_band = (np.abs(h) <= r) & (s >= 0) & (s <= length)
    band = np.where(in_band & (dn * side < 0), 0.0, band)   # in contact, heading into the wall
    hits = [band]
    for c in (a, b):                                        # the end disks
        m = p[:, None, :2] - c[None]                        # (T, W, 2)
        md = (m * d[:, None]).sum(-1)
        mm = (m * m).sum(-1)
        disc = md * md - mm + r * r
        with np.errstate(invalid="ignore"):
            t = -md - np.sqrt(disc)
        hits.append(np.where((mm > r * r) & (disc >= 0) & (t >= 0), t, inf))
        hits.append(np.where((mm <= r * r) & (md < 0), 0.0, inf))   # inside the disk, heading to its centre
    return np.min(np.stack(hits), axis=(0, 2))


__all__ = ["clearance_ahead"]
