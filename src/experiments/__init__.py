"""Experiments: many runs and their reports.

``settings`` (every setting of the investigation and its ladder), ``tables`` (CSV files),
``cluster`` and ``runner`` (many runs in a local pool or on a Dask cluster), ``sweep`` and
``sweep_report`` (the reproduction of the paper: rooms x action conditions x seeds),
``investigate``, ``investigate_report``, ``investigate_tables`` and ``investigate_figures``
(the invisible-wall investigation), ``bench`` (the benchmarks).
"""
