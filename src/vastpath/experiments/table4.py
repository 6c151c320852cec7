"""Table 4: DBO, SSA, IGWO and AMDBO on F1-F6 (pop 30, 500 iterations, 30 runs)."""

from vastpath.experiments.comparison import comparison_experiment
from vastpath.experiments.experiment import register
from vastpath.experiments.paper_values import TABLE4
from vastpath.experiments.run_sets import TABLE4_CELLS

DESCRIPTION = "DBO, SSA, IGWO, AMDBO on F1-F6: AVE/BEST/STD and rank-sum p vs AMDBO"
register(comparison_experiment("table4", "Table 4", DESCRIPTION, TABLE4_CELLS, TABLE4))
