"""Table 5, the ablation: DBO1 (Tent), DBO2 (reverse learning), DBO3 (adaptive variation) and
AMDBO on F2, F4, F6."""

from vastpath.experiments.comparison import comparison_experiment
from vastpath.experiments.experiment import register
from vastpath.experiments.paper_values import TABLE5
from vastpath.experiments.run_sets import TABLE5_CELLS

DESCRIPTION = "Ablation DBO1/DBO2/DBO3 vs AMDBO on F2, F4, F6: AVE/BEST/STD and rank-sum p"
register(comparison_experiment("table5", "Table 5", DESCRIPTION, TABLE5_CELLS, TABLE5))
