"""The optimize stage's figures: a problem's Pareto front and its designs in parameter space."""

from __future__ import annotations

import textwrap

from qvm.measures.columns import ALL_METRIC_UNITS, format_number
from qvm.plots import layout
from qvm.vehicle.parameters import PARAMETER_UNITS

__all__ = ["pareto_figure", "designs_figure"]

FRONT = "tab:blue"
REFERENCE = "tab:red"
KNEE = "tab:orange"


def _axis(name):
    unit = PARAMETER_UNITS.get(name) or ALL_METRIC_UNITS.get(name, "")
    unit = {"m/s^2": "m/s²", "1": "-", "N*s/m": "N·s/m"}.get(unit, unit)
    return f"{name} [{unit}]"


def pareto_figure(front, history, decision, path, *, dpi=120):
    """The front (first objective against the second; a third as colour), the reference design
    and the knee marked, and the hypervolume per generation beside it.

    Parameters
    ----------
    front : DataFrame
        ``pareto.parquet``: the varied parameters and the metrics, sorted by the first objective.
    history : DataFrame
        ``history.parquet``: generation, evaluations, best, hypervolume.
    decision : dict
        ``decision.json``: objectives, knee (row), reference (metrics), dominated, verdict, title.
    """
    objectives = decision["objectives"]
    fig, axes = layout.panels(1, 2, panel=(3.6, 3.0), gap=(1.0, 0.0), margins=(0.9, 0.9, 0.75, 1.0))
    ax, hv = axes[0]
    ref = decision["reference"]
    x_name = objectives[0]
    y_name = objectives[1] if len(objectives) > 1 else None
    if y_name is None:  # one objective: the best design against its variable
        x_name, y_name = decision["vary"][0], objectives[0]
    colour = front[objectives[2]] if len(objectives) > 2 else None
    if colour is None:
        ax.plot(front[x_name], front[y_name], "-", color=FRONT, lw=0.8, alpha=0.5)
        ax.scatter(front[x_name], front[y_name], s=14, color=FRONT, label="Pareto front", zorder=3)
    else:
        points = ax.scatter(
            front[x_name], front[y_name], s=16, c=colour, cmap="viridis", label="Pareto front", zorder=3
        )
        bar = fig.colorbar(points, ax=ax, pad=0.02)
        bar.set_label(_axis(objectives[2]))
    ax.scatter(
        [ref[x_name]],
        [ref[y_name]],
        marker="*",
        s=140,
        color=REFERENCE,
        zorder=4,
        label="reference design" + (" (dominated)" if decision.get("dominated") else ""),
    )
    if decision.get("knee") is not None:
        k = decision["knee"]
        ax.scatter(
            [front[x_name].iloc[k]],
            [front[y_name].iloc[k]],
            marker="D",
            s=60,
            facecolor="none",
            edgecolor=KNEE,
            lw=1.6,
            zorder=5,
            label=f"knee ({decision.get('knee_method', '')})",
        )
    ax.set_xlabel(_axis(x_name))
    ax.set_ylabel(_axis(y_name))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")  # clear of the reference, often far up and right
    ax.set_title("feasible non-dominated designs", fontsize=9)
    if history["hypervolume"].notna().any():
        hv.plot(history["evaluations"], history["hypervolume"], color=FRONT)
        hv.set_ylabel("hypervolume (objectives scaled to the final front) [-]")
    else:
        hv.plot(history["evaluations"], history["best"], color=FRONT)
        hv.set_ylabel(f"best {_axis(objectives[0])}")
    hv.set_xlabel("evaluations [-]")
    hv.grid(alpha=0.3)
    hv.set_title("convergence", fontsize=9)
    layout.suptitle(fig, decision["title"], fontsize=10)
    fig.text(
        0.5,
        0.12 / fig.get_figheight(),
        _wrap(decision["verdict"], 140),
        ha="center",
        va="bottom",
        fontsize=6.5,
    )
    layout.save(fig, path, dpi)


def _wrap(text, width):

    return "\n".join(textwrap.wrap(text, width))


def designs_figure(front, decision, path, *, dpi=120):
    """The front's designs in parameter space: each varied parameter against the first objective,
    coloured by the second, the reference value and the knee marked."""
    vary, objectives = decision["vary"], decision["objectives"]
    fig, axes = layout.panels(1, len(vary), panel=(3.2, 2.8), gap=(0.9, 0.0), margins=(0.9, 1.0, 0.6, 0.6))
    ref = decision["reference"]
    x = front[objectives[0]]
    for j, name in enumerate(vary):
        ax = axes[0, j]
        if len(objectives) > 1:
            points = ax.scatter(x, front[name], c=front[objectives[1]], cmap="viridis", s=16, zorder=3)
            if j == len(vary) - 1:
                fig.colorbar(points, ax=ax, pad=0.02).set_label(_axis(objectives[1]))
        else:
            ax.scatter(x, front[name], color=FRONT, s=16, zorder=3)
        ax.axhline(ref[name], color=REFERENCE, ls="--", lw=1.0, label=f"reference {format_number(ref[name])}")
        if decision.get("knee") is not None:
            k = decision["knee"]
            ax.scatter(
                [x.iloc[k]],
                [front[name].iloc[k]],
                marker="D",
                s=60,
                facecolor="none",
                edgecolor=KNEE,
                lw=1.6,
                zorder=5,
                label="knee",
            )
        ax.set_xlabel(_axis(objectives[0]))
        ax.set_ylabel(_axis(name))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    layout.suptitle(fig, f"{decision['title']}: front designs in parameter space", fontsize=10)
    layout.save(fig, path, dpi)
