"""Test campaigns: many model or run cases from one file, on Dask, into one dataset.

spec.py reads and expands campaign files, cases.py runs one case (on a worker),
engine.py distributes the cases, store.py keeps the journal and the Parquet
dataset, summary.py writes summary.md and its plots, compare.py overlays runs.
"""
