"""One robot's tolerance margin: p per engine as every robust range is scaled, and which factor limits it
(`run`), written out as margin.md, its tables and figure (`write`)."""

from pipeline.studies.margin.report import write_margin as write
from pipeline.studies.margin.study import MarginResults
from pipeline.studies.margin.study import run_margin as run

__all__ = ["MarginResults", "run", "write"]
