#!/usr/bin/env python3
"""Snakemake --cluster-status for SLURM: print running, success or failed for a job id.

Without it, Snakemake cannot notice a job that SLURM killed (time or memory limit).
The state comes from sacct where the site keeps accounting, else from scontrol
(which knows a finished job for MinJobAge seconds), else from squeue.
"""
import re
import subprocess
import sys

RUNNING = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "REQUEUED", "RESIZING", "SUSPENDED"}


def ask(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=30).stdout
    except (subprocess.SubprocessError, OSError):
        return ""


def state(jobid: str) -> str:
    out = ask(["sacct", "-j", jobid, "--format=State", "--noheader", "--parsable2", "-X"]).split()
    if out:
        return out[0].rstrip("+")
    m = re.search(r"JobState=(\S+)", ask(["scontrol", "show", "job", jobid]))
    if m:
        return m.group(1)
    out = ask(["squeue", "-j", jobid, "--noheader", "--states=all", "--format=%T"]).split()
    if out:
        return out[0]
    return "RUNNING"  # unknown: ask again later


s = state(sys.argv[1])
print("success" if s == "COMPLETED" else "running" if s in RUNNING else "failed")
