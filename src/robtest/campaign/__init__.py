"""Campaigns: many scenes, arms and run kinds at once, on one machine or a dask cluster.

A campaign file (:mod:`.spec`) names scenes, arms and what to run on each
(:mod:`.kinds`); every scene x arm x run kind is a task (:mod:`.tasks`)
keyed by the hashes of its inputs, run on dask.distributed (:mod:`.engine`),
each result recorded at once in a SQLite store (:mod:`.store`) so that a
campaign resumes where it stopped; :mod:`.summary` reads the figures back.
dask is needed only to run tasks, never to read or summarise.
"""

from .engine import ClusterOptions, RunReport, run_campaign, run_tasks
from .spec import Campaign, campaign_from_dict, load_campaign
from .store import STORE_NAME, ResultStore
from .summary import campaign_summary, summary_text
from .tasks import Task, campaign_tasks, execute_task

__all__ = [
    "Campaign",
    "ClusterOptions",
    "ResultStore",
    "RunReport",
    "STORE_NAME",
    "Task",
    "campaign_from_dict",
    "campaign_summary",
    "campaign_tasks",
    "execute_task",
    "load_campaign",
    "run_campaign",
    "run_tasks",
    "summary_text",
]
