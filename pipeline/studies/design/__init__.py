"""Section 4 run forwards: designs with a vertical toe force at each crouch, simulated, beside the grid's best
(`run`), written out as procedure.md, candidates and the loci (`write`)."""

from pipeline.studies.design.procedure import GridStudy
from pipeline.studies.design.report import write_procedure as write
from pipeline.studies.design.study import ProcedureResults
from pipeline.studies.design.study import run_procedure as run

__all__ = ["GridStudy", "ProcedureResults", "run", "write"]
