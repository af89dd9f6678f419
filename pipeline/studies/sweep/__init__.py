"""The sweep, the nominal study of `python -m pipeline`: its stages (the grid simulated, filtered, clustered,
Section 4's model, stability, replays, the paper's means in other engines, the robust ensembles), the DAG
that runs them and the report, tables, figures and recordings that write them out."""
