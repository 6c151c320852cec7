"""Run machinery shared by the experiments and ``plan-batch``: campaigns of seeded runs, a
resumable results store and the executors they run on."""

from vastpath.runs.campaign import Campaign, Record, Settings
from vastpath.runs.runner import run_campaign

__all__ = ["Campaign", "Record", "Settings", "run_campaign"]
