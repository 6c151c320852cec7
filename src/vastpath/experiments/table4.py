"""Table 4: DBO, SSA, IGWO and AMDBO on F1-F6 (pop 30, 500 iterations, 30 runs)."""

from vastpath.experiments.experiment import register
from vastpath.experiments.function_suite import comparison_experiment
from vastpath.experiments.paper_values import TABLE4

FUNCTIONS = ("F1", "F2", "F3", "F4", "F5", "F6")
ALGORITHMS = ("dbo", "ssa", "igwo", "amdbo")

register(
    comparison_experiment(
        "table4",
        "Table 4",
        "DBO, SSA, IGWO, AMDBO on F1-F6: AVE/BEST/STD and rank-sum p vs AMDBO",
        FUNCTIONS,
        ALGORITHMS,
        TABLE4,
    )
)
