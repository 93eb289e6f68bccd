"""Measures: what a trained model's states and predictions show, and the rules that turn
numbers into verdicts.

``stats`` (intervals over seeds, paired differences), ``checks``, ``geometry`` and ``shape``
(the pieces of the metrics), ``metrics`` (topology and geometry of the latent states; loads
neither the simulator nor torch), ``probe`` (the behavioural test of the forward model at the
invisible wall), ``verdicts`` (every rule, as pure functions of table rows).
"""
