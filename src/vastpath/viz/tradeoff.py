"""The length / turn trade-off figure of the ``tradeoff`` experiment."""

from __future__ import annotations

from pathlib import Path

from vastpath.viz.maps import save_figure


def plot_tradeoff(rows: list[dict[str, float]], path: Path) -> Path:
    """Mean turn sum T against mean length L per swept ``km_per_rad`` (error bars: std)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot()
    ax.errorbar([r["L_mean"] for r in rows], [r["T_mean"] for r in rows],
                xerr=[r["L_std"] for r in rows], yerr=[r["T_std"] for r in rows],
                marker="o", capsize=3)  # fmt: skip
    for r in rows:
        ax.annotate(f"{r['km_per_rad']:g} km/rad", (r["L_mean"], r["T_mean"]),
                    textcoords="offset points", xytext=(5, 5), fontsize=8)  # fmt: skip
    ax.set_xlabel("route length L (km)")
    ax.set_ylabel("turn sum T (rad)")
    ax.set_title("Layer-2 trade-off: km of detour one radian of turn is worth")
    fig.tight_layout()
    return save_figure(fig, path)
