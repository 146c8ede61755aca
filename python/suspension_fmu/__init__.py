"""suspension_fmu: the optimisation campaigns of suspension-fmu on a Dask cluster.

The Rust command line (`suspension-fmu optimize ... --evaluator stdio`) keeps the algorithm,
the records and the output files; this package evaluates its batches as Dask tasks, each
worker loading the FMU with fmpy (`evaluate.py`), and drives the exchange (`campaign.py`).
"""
