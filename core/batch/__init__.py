"""Headless batch previews: a jobs file (JSON or CSV) to motions, MP4s, contact sheets and a
gallery page, locally (N worker processes) or on a Dask cluster.

    python -m core batch JOBS.json --out DIR [--force] [--workers N] [--scheduler ADDRESS]

Modules: jobs (the file, its fields and defaults, the job hash), worker (one job, start to
finish, write-then-rename), render (the bpy stages, through addon/preview.py), runner (local /
pool / Dask), progress (terminal bars), report (report.json and index.html), cli.
No bpy at import time: only a process that renders imports it.
"""
