"""The seed studies, each runnable as ``python -m flexdyn.experiments.NAME --out DIR``.

Every module writes PNG plots and a ``summary.json`` (parameters and key figures) into DIR.

- ``seed_ch7``: prescribed-motion (inverse dynamics) simulations of the Table 7.2 arm, Figs 7.8-7.11.
- ``seed_ch8``: PD-controlled forward dynamics of the Table 8.2 arm, Figs 8.5-8.8.
- ``work_precision``: wall time versus end-effector error for CVODE, RK4 and Newmark-beta.
"""
