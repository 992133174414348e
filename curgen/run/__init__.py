"""How the studies are run: the plan of units and their cache keys (`units`), where they compute (`backends`:
this process, worker processes, Dask), the run itself and the CSVs it assembles (`runner`), and what the
manifest records (`provenance`, `machine`). Nothing here enters a unit's rows."""
