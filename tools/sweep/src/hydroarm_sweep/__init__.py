"""hydroarm-sweep: Monte-Carlo robustness sweep of the hydroarm plant + controller FMUs on
Dask distributed (see tools/sweep/README.md)."""
