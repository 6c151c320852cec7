"""AMDBO (Sec. 3.4.2) and the one-strategy ablations DBO1-3 of Table 5: the DBO loop of
``dbo.py`` with the strategies of ``strategies.py`` (Eq. 29-31) switched on."""

from vastpath.optim.optimisers.dbo import register_variant

for _name in ("dbo1", "dbo2", "dbo3", "amdbo"):
    register_variant(_name)
