"""Learning: the windows a model learns from, the model, its training and using it.

Bottom to top: ``data`` (windows, the 2:1 time split, the action conditions, the privileged
extra inputs), ``model`` (:class:`PredictiveModel` and its :class:`ModelConfig`), ``config``
(:class:`TrainConfig`, what defines a run; :class:`RunOptions`, how it is written), ``step``
(the shared-frame training step and its evaluation), ``rollout`` (open-loop prediction of k
steps), ``explore`` (curious exploration: walks chosen from the agent's own predictions),
``runs`` (run folders), ``inference`` (``encode``, ``predict``), ``train``. Built on
:mod:`src.world` only.
"""
