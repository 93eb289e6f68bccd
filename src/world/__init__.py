"""The world: rooms, the 1-D camera, the agent's body and its policies, and what a walk records.

Bottom to top: ``actions`` (the (v, w) action space), ``rooms`` (the three rooms as wall
segments), ``texture`` (the stripes of textured walls), ``camera`` (ray casting, rendering),
``physics`` (the pymunk body, :class:`World`, and its sticky-walls option),
``policy`` (the random move-or-turn walk), ``trajectory`` (``collect``, ``walk``, files),
``moves`` (what happened to each move: the one definition of a *stop*), ``image_change`` (how
much each kind of step changes the image), ``topdown`` (the room
from above), ``env`` and ``registration`` (the Gymnasium environment). Nothing here knows
about learning.
"""
