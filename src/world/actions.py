"""The agent's action space (paper): each step is a forward move by v in (0, V_MAX) px or a
turn by w in (-W_MAX, W_MAX) rad, written as the 2-vector (v, w) with the unused entry 0.
The network sees actions scaled to [-1, 1] (:func:`src.learning.data.scale_actions`)."""
from __future__ import annotations

import math

V_MAX = 10.0
"""A forward move is v ~ U(0, V_MAX) px (paper: speed bounded by (0, 10))."""
W_MAX = math.pi / 2
"""A turn is w ~ U(-W_MAX, W_MAX) rad (paper: rotation within (-pi/2, pi/2))."""

__all__ = ["V_MAX", "W_MAX"]
