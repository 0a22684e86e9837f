"""``robtest campaign``: run many scenes, arms and run kinds as tasks, resuming what is done."""

from __future__ import annotations

import argparse
import sys

from .args import worker_count

DESCRIPTION = (
    "Run every scene x arm x run of CAMPAIGN as a task on dask.distributed (an embedded "
    "cluster on this machine, or --scheduler), recording each result at once in the "
    "results folder's store; running again resumes what is not done. "
    "Exit status 1 when some runs failed (the summary lists them)."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("campaign", metavar="CAMPAIGN", help="campaign file (YAML or JSON)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("-j", "--jobs", type=worker_count, metavar="N",
                       help="worker processes of the embedded cluster, one task each (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the existing dask cluster at ADDRESS (tcp://host:8786) instead")
    p.add_argument("--dashboard", action="store_true",
                   help="serve the embedded cluster's dashboard on 127.0.0.1 and print its address")
    p.add_argument("--retry-failed", action="store_true", help="run again the runs recorded as failed")
    p.add_argument("--summary", action="store_true",
                   help="run nothing: print what the store holds for this campaign")
    p.add_argument("--json", metavar="OUT", help="write the summary file here")
    p.add_argument("--force", action="store_true", help="replace OUT even if robtest did not write it")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line and no summary")


def run(args: argparse.Namespace) -> int:
    from ..campaign import (
        STORE_NAME,
        ClusterOptions,
        ResultStore,
        campaign_summary,
        campaign_tasks,
        load_campaign,
        run_campaign,
        summary_text,
    )
    from ..campaign.engine import distributed
    from ..io import check_outputs, json_text, write_outputs
    from .progress import CampaignLine

    if not args.summary:
        distributed()  # say how to install it before reading a single scene
    campaign = load_campaign(args.campaign)
    guard = {"force": args.force, "inputs": [args.campaign]}
    if args.json:
        check_outputs([args.json], **guard)  # refused before the campaign runs
    tasks = campaign_tasks(campaign)
    if not args.summary:
        line = CampaignLine(enabled=not args.quiet)
        cluster = ClusterOptions(jobs=args.jobs, scheduler=args.scheduler, dashboard=args.dashboard)
        try:
            report = run_campaign(campaign, cluster, retry_failed=args.retry_failed,
                                  on_progress=line.update, tasks=tasks, on_cluster=line.cluster)
        except KeyboardInterrupt:
            line.close()
            print(f"robtest campaign: interrupted; {line.recorded} runs recorded this time, "
                  "run the same command to resume", file=sys.stderr)
            return 130
        finally:
            line.close()
        if not args.quiet:
            print(f"{report.done + report.failed} runs done ({report.failed} failed, "
                  f"{report.retried} retried), {report.skipped} done before, in {report.elapsed_s:.1f} s")
    with ResultStore(campaign.results / STORE_NAME, read_only=True) as store:
        summary = campaign_summary(campaign, tasks, store)
    if args.json:
        for path in write_outputs({args.json: json_text(summary)}, **guard):
            if not args.quiet:
                print(f"wrote {path}")
    if not args.quiet:
        print(summary_text(summary))
    return 1 if summary["counts"].get("failed") else 0
