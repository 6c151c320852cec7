"""Table 5, the ablation: DBO1 (Tent), DBO2 (reverse learning), DBO3 (adaptive variation) and
AMDBO on F2, F4, F6."""

from vastpath.experiments.experiment import register
from vastpath.experiments.function_suite import comparison_experiment
from vastpath.experiments.paper_values import TABLE5

FUNCTIONS = ("F2", "F4", "F6")
ALGORITHMS = ("dbo1", "dbo2", "dbo3", "amdbo")

register(
    comparison_experiment(
        "table5",
        "Table 5",
        "Ablation DBO1/DBO2/DBO3 vs AMDBO on F2, F4, F6: AVE/BEST/STD and rank-sum p",
        FUNCTIONS,
        ALGORITHMS,
        TABLE5,
    )
)
