"""The agent's first-person 1-D camera (book chapter "Building the rooms").

The image is 3 x 256: one ray per pixel, spread evenly over a field of view of pi/2
centred on the heading. Pixel ``i`` looks along

    phi_i = theta + fov/2 - (i + 1/2) * fov / 256,

so pixel 0 is the left edge of the view. Each pixel takes the colour of the first
*visible* wall its ray hits. A ray from p along d = (cos phi, sin phi) meets the segment
a + s (b - a) where

    t = cross(a - p, e) / cross(d, e),   s = cross(a - p, d) / cross(d, e),   e = b - a,

with a hit when t > 0 and 0 <= s <= 1; the nearest hit wins. The optional fog
(Flatland's distance shading, off by default) multiplies the colour by
``max(0, 1 - t / fog)``.

Everything is vectorised over poses and rays, with a small loop over walls, and done in
float64 (it agrees with pymunk's ``segment_query_first`` to ~1e-12).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .rooms import Room, as_room, with_texture
from .texture import paint

FOV = np.pi / 2
"""Field of view in radians (paper: pi/2). Across the package a field of view named ``fov`` is in
radians, one named ``fov_deg`` in degrees (:class:`src.TrainConfig`'s, the command line's)."""
RESOLUTION = 256
"""Pixels (rays) per image (paper: 3 x 256)."""
_CHUNK = 512  # poses per block: keeps the temporaries in cache


def check_poses(poses) -> np.ndarray:
    """Return ``poses`` as float64 (N, 3), or raise :class:`InputError` saying what is wrong."""
    p = np.asarray(poses, dtype=np.float64)
    if p.ndim == 1 and p.shape == (3,):
        p = p[None]
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"poses must have shape (N, 3) as (x, y, theta), got {tuple(p.shape)}")
    if not np.all(np.isfinite(p)):
        raise InputError("poses contain NaN or inf")
    return p


def check_fov(fov) -> float:
    """``fov`` as a float, or a one-line :class:`InputError` unless it is a field of view in
    radians, in (0, 2 pi]: ``fov=90`` (degrees by mistake) is refused, not a 90-radian view."""
    try:
        value = float(fov)
    except (TypeError, ValueError):
        raise InputError(f"fov must be a field of view in radians, got {fov!r}") from None
    if not (0.0 < value <= 2 * np.pi + 1e-12):
        hint = f" (for {value:g} degrees pass fov=math.radians({value:g}))" if 2 * np.pi < value <= 360 else ""
        raise InputError(f"fov is the field of view in radians, in (0, 2 pi]; got {fov!r}{hint}")
    return value


def check_fog(fog) -> None:
    """Refuse in one line a ``fog`` that is neither None nor a positive range in px."""
    if fog is not None and (isinstance(fog, bool) or not isinstance(fog, (int, float, np.integer, np.floating))
                            or not (np.isfinite(fog) and fog > 0)):
        raise InputError(f"fog must be a positive range in px or None, got {fog!r}")


def ray_angles(theta: np.ndarray, fov: float = FOV, resolution: int = RESOLUTION) -> np.ndarray:
    """Angles (N, R) of the rays of poses with headings ``theta`` (N,)."""
    offsets = fov / 2 - (np.arange(resolution) + 0.5) * fov / resolution  # (R,)
    return np.asarray(theta, dtype=np.float64)[:, None] + offsets[None, :]


def cast(room: Room | str, poses, fov: float = FOV, resolution: int = RESOLUTION, visible_only: bool = True):
    """Cast every ray of every pose in ``room`` (a :class:`~src.world.rooms.Room` or a room's name).

    Returns ``(dist, wall)``: float64 (N, R) distance to the first hit and int (N, R) index
    of the wall hit, into ``room.walls`` (-1 where a ray hits nothing).
    """
    room = as_room(room)
    poses = check_poses(poses)
    fov = check_fov(fov)
    index = np.array([i for i, w in enumerate(room.walls) if w.visible or not visible_only], dtype=np.int64)
    seg = room.segments()[index]  # (W, 2, 2)
    n = len(poses)
    dist = np.full((n, resolution), np.inf)
    wall = np.full((n, resolution), -1, dtype=np.int64)
    for start in range(0, n, _CHUNK):
        p = poses[start:start + _CHUNK]
        phi = ray_angles(p[:, 2], fov, resolution)  # (n, R)
        dx, dy = np.cos(phi), np.sin(phi)
        px, py = p[:, 0:1], p[:, 1:2]  # (n, 1)
        best = np.full(phi.shape, np.inf)
        arg = np.full(phi.shape, -1, dtype=np.int64)
        for k, ((ax, ay), (bx, by)) in enumerate(seg):
            qax, qay, qbx, qby = ax - px, ay - py, bx - px, by - py  # (n, 1): p -> a, p -> b
            ca = dx * qay - dy * qax  # cross(d, a - p), (n, R)
            cb = dx * qby - dy * qbx  # cross(d, b - p)
            # a and b on opposite sides of the ray's line <=> 0 <= s <= 1; and
            # cross(d, e) = cb - ca, cross(a - p, e) = cross(a - p, b - p).
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (qax * qby - qay * qbx) / (cb - ca)
            hit = (ca * cb <= 0) & (t > 0) & (t < best)
            np.copyto(best, t, where=hit)
            np.copyto(arg, index[k], where=hit)
        dist[start:start + len(p)] = best
        wall[start:start + len(p)] = arg
    return dist, wall


def render(room: Room | str, poses, fog: float | None = None, fov: float = FOV, resolution: int = RESOLUTION,
           texture=None) -> np.ndarray:
    """First-person images of ``room`` (a :class:`~src.world.rooms.Room` or a room's name) from
    ``poses`` (N, 3) as float32 (N, 3, 256) in [0, 1], channels first: ``images[i, c, j]`` is
    colour c of pixel j (``plt.imshow`` wants ``images[i].T[None]``, (1, 256, 3)).

    ``fog``: None (default) for flat colours, or a range in px for Flatland's shading; ``fov``:
    the field of view in radians, in (0, 2 pi] (paper: pi/2; 2 pi is panoramic).
    ``texture``: None (default) paints the walls as ``room.texture`` says (flat in the paper's
    rooms); a stripe width in px (0: flat) repaints them (:mod:`src.world.texture`).
    """
    check_fog(fog)
    room = as_room(room) if texture is None else with_texture(room, texture)
    dist, wall = cast(room, poses, fov, resolution)
    if room.texture > 0:  # the hit points, for the stripes' positions along the walls
        p = check_poses(poses)
        phi = ray_angles(p[:, 2], fov, resolution)  # (N, R)
        with np.errstate(invalid="ignore"):
            hx, hy = p[:, 0:1] + dist * np.cos(phi), p[:, 1:2] + dist * np.sin(phi)
        img = paint(room, wall, hx, hy)  # (N, R, 3)
    else:
        img = paint(room, wall, None, None)  # (N, R, 3): flat colours
    if fog is not None:
        img = img * np.clip(1.0 - dist / fog, 0.0, 1.0)[..., None]
    return np.ascontiguousarray(img.transpose(0, 2, 1), dtype=np.float32)  # (N, 3, R)


def cast_pymunk(room: Room, poses, fov: float = FOV, resolution: int = RESOLUTION):
    """The reference camera: one pymunk ``segment_query_first`` per ray, as in
    simple-playgrounds' legacy sensor. Same return values as :func:`cast`; ~40x slower.

    Invisible walls are left out of the query space, so rays pass through them.
    """
    import math

    import pymunk

    poses = check_poses(poses)
    fov = check_fov(fov)
    space = pymunk.Space()
    shapes = {}
    for i, w in enumerate(room.walls):
        if w.visible:
            seg = pymunk.Segment(space.static_body, w.a, w.b, 0.0)
            space.add(seg)
            shapes[seg] = i
    reach = 3.0 * room.size  # longer than any ray inside the room
    everything = pymunk.ShapeFilter()
    dist = np.full((len(poses), resolution), np.inf)
    wall = np.full((len(poses), resolution), -1, dtype=np.int64)
    angles = ray_angles(poses[:, 2], fov, resolution).tolist()
    for n, (x, y, _) in enumerate(poses.tolist()):
        for r, phi in enumerate(angles[n]):
            hit = space.segment_query_first((x, y), (x + reach * math.cos(phi), y + reach * math.sin(phi)), 0.0, everything)
            if hit is not None:
                dist[n, r] = hit.alpha * reach
                wall[n, r] = shapes[hit.shape]
    return dist, wall
