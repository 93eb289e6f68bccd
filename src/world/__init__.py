"""The world: rooms, the 1-D camera, the agent's body and its policies, and what a walk records.

Bottom to top: ``actions`` (the (v, w) action space), ``rooms`` (the three rooms as wall
segments), ``camera`` (ray casting, rendering), ``physics`` (the pymunk body, :class:`World`),
``policy`` (the random move-or-turn walk, and its sampler for the environment), ``trajectory``
(``collect``, ``walk``, files), ``moves`` (what happened to each move: the one definition of a
*stop*), ``topdown`` (the room from above), ``env`` and ``registration`` (the Gymnasium
environment), ``rollout`` (an episode as a trajectory). Nothing here knows about learning.
"""
