"""What the paper and the README show, drawn from runs, records and evaluations.

:mod:`~vine_mujoco.report.figures` draws the paper's figures (``vine-mujoco report``),
:mod:`~vine_mujoco.report.tables` the README's results table (``report --table``) and
:mod:`~vine_mujoco.report.compare` the algorithm comparison's table, figure and run
records (``vine-mujoco compare``), :mod:`~vine_mujoco.report.replay` a replay's table,
overlay video and figure (``vine-mujoco replay``).
"""

from vine_mujoco.report.figures import load_evaluation, make_report, read_monitor

__all__ = ["load_evaluation", "make_report", "read_monitor"]
