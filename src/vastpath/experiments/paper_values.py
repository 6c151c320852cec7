"""The paper's own numbers, copied as printed, so every table and figure can stand beside them.

Values are kept as the printed text (``float()`` reads them). Tables 2, 4 and 5 are typed as
the paper prints them, one row a line (:func:`printed_rows` reads them): Table 2 maps
``map -> method -> (HL, HT, HP)``, Tables 4 and 5 ``function -> algorithm -> (AVE, BEST,
STD)``, methods and algorithms by their vastpath names. The settings the paper states for its
experiments (Fig. 1's colony, Fig. 6's parameter values, Sec. 4.3.1's map radius) are here too.
"""

from collections.abc import Mapping

Row = tuple[str, ...]
"""A row's values as printed."""

TABLE3: Mapping[str, tuple[str, int, str, str]] = {
    # function: (definition, dimensionality, search space, theoretical value), Table 3
    "F1": (r"F_1(x) = \sum_{i=1}^n x_i^2", 30, "[-100, 100]", "0"),
    "F2": (
        r"F_2(x) = \sum_{i=1}^{n-1} [100(x_{i+1} - x_i^2)^2 + (x_i - 1)^2]",
        30,
        "[-30, 30]",
        "0",
    ),
    "F3": (r"F_3(x) = \sum_{i=1}^n -x_i \sin(\sqrt{ x_i })", 30, "[-500, 500]", "-12569.5"),
    "F4": (
        r"F_4(x) = \frac{1}{4000} \sum_{i=1}^n x_i^2 - \prod_{i=1}^n "
        r"\cos\left(\frac{x_i}{\sqrt{i}}\right) + 1",
        30,
        "[-600, 600]",
        "0",
    ),
    "F5": (
        r"F_5(x) = \left[\frac{1}{500} + \sum_{j=1}^{25} "
        r"\frac{1}{j + \sum_{i=1}^2 (x_i - a_{ij})^6} \right]^{-1}",
        2,
        "[-65.536, 65.536]",
        "1",
    ),
    "F6": (
        r"F_6(x) = 4x_1^2 - 2.1x_1^4 + \frac{1}{3}x_1^6 + x_1x_2 - 4x_2^2 + 4x_2^4",
        2,
        "[-5, 5]",
        "1.0316285",
    ),
}


def printed_rows(text: str) -> dict[str, dict[str, tuple[str, ...]]]:
    """``group -> name -> values`` from lines ``group name value value ...``."""
    table: dict[str, dict[str, tuple[str, ...]]] = {}
    for line in text.strip().splitlines():
        group, name, *values = line.split()
        table.setdefault(group, {})[name] = tuple(values)
    return table


TABLE2: Mapping[str, Mapping[str, Row]] = printed_rows(
    """
m1 aco    1402  0.375  0.614
m1 ga     1329  0.592  0.625
m1 iaco   1161  0.322  0.614
m1 dstar  1615  0.977  0.568
m2 aco    5108  1.008  0.417
m2 ga     5717  1.283  0.458
m2 iaco   4298  0.842  0.411
m2 dstar  6787  1.255  0.458
"""
)
"""Table 2: (HL, HT, HP) per map and heading method."""

TABLE4: Mapping[str, Mapping[str, Row]] = printed_rows(
    """
F1 dbo    1.59E-109  7.35E-159  7.68E-124
F1 ssa    1.63E-57   1.25E-146  7.48E-63
F1 igwo   3.27E-29   1.68E-35   9.34E-27
F1 amdbo  3.67E-149  3.82E-196  3.18E-147
F2 dbo    1.30E-03   4.05E-05   1.10E-03
F2 ssa    1.42E-03   4.29E-04   2.16E-03
F2 igwo   1.17E-03   1.68E-03   1.84E-03
F2 amdbo  7.48E-04   9.61E-05   5.25E-04
F3 dbo    -9.19E+03  -1.23E+04  1.95E+03
F3 ssa    -8.57E+03  -9.64E+03  5.21E+02
F3 igwo   -7.38E+03  -1.07E+04  1.62E+03
F3 amdbo  -1.17E+04  -1.26E+04  9.93E+02
F4 dbo    1.15E-13   0.00E+00   6.27E-13
F4 ssa    0.00E+00   0.00E+00   0.00E+00
F4 igwo   3.87E-03   0.00E+00   6.41E-03
F4 amdbo  0.00E+00   0.00E+00   0.00E+00
F5 dbo    1.30E+00   9.98E-01   6.97E-01
F5 ssa    5.03E+00   9.98E-01   5.17E+00
F5 igwo   9.98E-01   9.98E-01   1.80E-16
F5 amdbo  1.16E+00   9.98E-01   4.58E-01
F6 dbo    -1.03E+00  -1.03E+00  4.85E-16
F6 ssa    -1.03E+00  -1.03E+00  5.46E-16
F6 igwo   -1.03E+00  -1.03E+00  8.14E-16
F6 amdbo  -1.03E+00  -1.03E+00  3.92E-16
"""
)
"""Table 4: (AVE, BEST, STD) per function and algorithm."""

TABLE5: Mapping[str, Mapping[str, Row]] = printed_rows(
    """
F2 dbo1   0.001158   0.000125   0.001005
F2 dbo2   0.000597   8.40E-05   0.000548
F2 dbo3   0.000885   5.26E-05   0.000647
F2 amdbo  0.001214   0.000194   0.000936
F4 dbo1   0.000784   0.000307   0.000412
F4 dbo2   0.000837   0.000307   0.00039
F4 dbo3   0.000553   0.000307   0.000354
F4 amdbo  0.000921   0.000307   0.000498
F6 dbo1   -1.03163   -1.03163   6.45E-16
F6 dbo2   -1.03163   -1.03163   1.10E-15
F6 dbo3   -1.03163   -1.03163   5.61E-16
F6 amdbo  -1.03163   -1.03163   5.98E-16
"""
)
"""Table 5: (AVE, BEST, STD) per function and algorithm."""

TABLE6: Mapping[str, tuple[str, str, str]] = {
    # indicator: (AMDBO, DBO, proposed method), Table 6 as printed
    "L_km": ("4825", "4536", "3753"),
    "H_m": ("4466", "4843", "4674"),
    "T": ("16", "42.2", "7.9"),
    "Df_km": ("2.14", "1.13", "2.23"),
}
TABLE6_COLUMN = {"direct-amdbo": 0, "direct-dbo": 1, "two-layer": 2}
"""Which of Table 6's columns is which vastpath method."""
FIG16 = {"two-layer": ("1007", "81"), "direct-dbo": ("2091", "574")}
"""Final cost and the iteration it converged at, per method (Sec. 4.3.2 text on Fig. 16)."""
CLAIM = "two-layer final cost 31.87% below direct AMDBO and 52.05% below direct DBO"
"""The central claim of Sec. 4.3.2."""

FIG1 = {"pso": (38, 16), "ga": (42, 18), "aco": (36, 7)}
"""Cells occupied and turns of each method's path, as printed in Sec. 2.1.1."""
FIG1_ACO = {"ants": 10, "alpha": 1.0, "beta": 5.0, "q": 5.0, "rho": 0.7}
"""The grid ant colony of Sec. 2.1.1 (M, alpha, beta, Q, rho)."""
FIG1_PSO = {"w_max": 0.5, "w_min": 0.5, "c1": 1.0, "c2": 1.0}
FIG1_GA = {"crossover": 0.7, "mutation": 0.05}
FIG1_POPULATION = 20
"""Particles of PSO and individuals of GA in Sec. 2.1.1."""

FIG6_BASE = {"alpha": 2.0, "beta": 3.0, "rho": 0.2}
"""IACO's base parameters in Sec. 4.1.1; one varies at a time over ``FIG6_VALUES``."""
FIG6_VALUES = {
    "alpha": ("1", "1.5", "2", "2.5", "3"),
    "rho": ("0.1", "0.2", "0.3", "0.5", "0.8"),
    "beta": ("1", "3", "5", "7", "9"),
}

MAP_RADIUS_KM = 700.0
"""Radius of the paper's layer-1 map (Sec. 4.3.1)."""
POP_SIZE = 30
"""Population of every algorithm in Tables 4 and 5 (Sec. 4.2)."""
