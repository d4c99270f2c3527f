"""Figures. Every function takes data (and optionally a matplotlib ``Axes``) and returns the
figure; nothing here runs a solver, and no solver imports this module.

Uses matplotlib's Agg backend unless another backend was chosen already, so figures render
without a display.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

__all__ = [
    "convergence_plot",
    "run_convergence_plot",
    "front_plot",
    "box_plot",
    "route_plot_3d",
    "route_figure_plotly",
    "route_geometry",
    "flight_plot",
    "arcs_too_small",
    "save_figure",
]

_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            matplotlib.use("Agg")
        except Exception:  # pragma: no cover - a backend already in use stays
            pass
    import matplotlib.pyplot as plt

    return plt


def _axes(ax, figsize=(7.0, 4.2)):
    plt = _pyplot()
    if ax is None:
        figure, ax = plt.subplots(figsize=figsize, layout="constrained")
        return figure, ax
    return ax.figure, ax


def _stack(series: Sequence[np.ndarray]) -> np.ndarray:
    """Stack per-seed series of different lengths (early stops) padding with the last value."""
    length = max(len(s) for s in series)
    out = np.full((len(series), length), np.nan)
    for row, values in enumerate(series):
        values = np.asarray(values, dtype=float)
        out[row, : len(values)] = values
        if len(values):
            out[row, len(values):] = values[-1]
    out[~np.isfinite(out)] = np.nan
    return out


def convergence_plot(series: Mapping[str, Sequence[np.ndarray]], title: str = "", ylabel: str = "length (m)",
                     optimum: float | None = None, ax=None):
    """Mean over seeds (line) and spread (min-max band, and +-1 standard deviation) of a
    per-generation series, one colour per algorithm.

    Parameters
    ----------
    series : mapping of algorithm name to a list of per-seed arrays (one value per generation)
    optimum : float, optional
        Drawn as a dashed horizontal line (the exact optimum).
    """
    figure, ax = _axes(ax, figsize=(9.5, 4.2))
    for colour, (name, runs) in zip(_COLOURS, series.items()):
        if not runs:
            continue
        data = _stack(runs)
        generations = np.arange(data.shape[1])
        with np.errstate(all="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(data, axis=0)
                low = np.nanmin(data, axis=0)
                high = np.nanmax(data, axis=0)
                deviation = np.nanstd(data, axis=0)
        ax.plot(generations, mean, color=colour, label=f"{name}: mean of {len(runs)} seeds", linewidth=1.6)
        ax.fill_between(generations, low, high, color=colour, alpha=0.12, linewidth=0,
                        label=f"{name}: min-max over seeds")
        ax.fill_between(generations, mean - deviation, mean + deviation, color=colour, alpha=0.22, linewidth=0,
                        label=f"{name}: mean +- 1 std")
    if optimum is not None and math.isfinite(optimum):
        ax.axhline(optimum, color="black", linestyle="--", linewidth=1.0, label=f"exact optimum {optimum:,.2f} m")
    ax.set_xlabel("generation")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        # Beside the axes, not over them: inside, it hid the GA's mean line after generation 330.
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")
    return figure


def run_convergence_plot(best: Sequence[float], mean: Sequence[float] | None = None, title: str = "",
                         optimum: float | None = None, ax=None):
    """One run's best length and population mean length per generation (a saved result's
    ``history``)."""
    figure, ax = _axes(ax)
    best = np.asarray(best, dtype=float)
    generations = np.arange(best.shape[0])
    ax.plot(generations, np.where(np.isfinite(best), best, np.nan), color=_COLOURS[0], linewidth=1.6,
            label="best length")
    if mean is not None:
        mean = np.asarray(mean, dtype=float)
        ax.plot(np.arange(mean.shape[0]), np.where(np.isfinite(mean), mean, np.nan), color=_COLOURS[1],
                linewidth=1.2, label="population mean length")
    if optimum is not None and math.isfinite(optimum):
        ax.axhline(optimum, color="black", linestyle="--", linewidth=1.0, label=f"exact optimum {optimum:,.2f} m")
    ax.set_xlabel("generation")
    ax.set_ylabel("length (m)")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return figure


#: Offsets (points) tried in turn for a point's number: rings of eight directions, nearest first.
_LABEL_OFFSETS = tuple((round(radius * math.cos(angle)) - 3, round(radius * math.sin(angle)) - 3)
                       for radius in (7, 15, 25, 37, 52) for angle in np.linspace(math.pi / 4, 2.25 * math.pi, 8,
                                                                                 endpoint=False))


def _number_points(figure, ax, xs, ys) -> None:
    """Number each point, at the first offset where its number overlaps no number placed before
    (close points on a front had their numbers drawn over each other)."""
    renderer = None
    placed = []
    for number, (x, y) in enumerate(zip(xs, ys), start=1):
        for offset in _LABEL_OFFSETS:
            label = ax.annotate(str(number), (x, y), textcoords="offset points", xytext=offset, fontsize="small")
            if renderer is None:
                figure.canvas.draw()
                renderer = figure.canvas.get_renderer()
            box = label.get_window_extent(renderer).padded(3)  # a margin for the layout's last adjustments
            if not any(box.overlaps(other) for other in placed) or offset == _LABEL_OFFSETS[-1]:
                placed.append(box)
                break
            label.remove()


def front_plot(lengths: Sequence[float], values: Sequence[float], kind: str, title: str = "", ax=None):
    """A front of non-dominated routes: length (m) against corrections (``kind="pareto"``) or
    against the probability of arriving (``kind="reliability"``), each point numbered."""
    if kind not in ("pareto", "reliability"):
        raise ValueError(f"kind must be pareto or reliability, got {kind!r}")
    figure, ax = _axes(ax)
    lengths = np.asarray(lengths, dtype=float) / 1000.0
    values = np.asarray(values, dtype=float)
    ax.step(lengths, values, where="post", color=_COLOURS[0], alpha=0.5, linewidth=1.0)
    ax.plot(lengths, values, "o", color=_COLOURS[0], label="non-dominated route")
    _number_points(figure, ax, lengths, values)
    ax.set_xlabel("length (km)")
    if kind == "pareto":
        ax.set_ylabel("corrections (count)")
        ax.yaxis.get_major_locator().set_params(integer=True)
    else:
        ax.set_ylabel("probability of arriving (0-1)")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return figure


def box_plot(values: Mapping[str, Sequence[float]], title: str = "", ylabel: str = "final length (m)",
             optimum: float | None = None, ax=None):
    """Box plot of final values per algorithm (one box per key)."""
    figure, ax = _axes(ax, figsize=(max(4.0, 1.4 * len(values) + 2), 4.2))
    names = list(values)
    data = [np.asarray([v for v in values[name] if v is not None and math.isfinite(v)]) for name in names]
    parts = ax.boxplot(data, tick_labels=names, showmeans=True)
    # Label what the marks mean: the box (quartiles), its line (median), the triangle (mean).
    handles = [parts["boxes"][0], parts["medians"][0], parts["means"][0]] if parts["boxes"] else []
    labels = ["box: quartiles, whiskers 1.5 IQR", "line: median", "triangle: mean"][:len(handles)]
    if optimum is not None and math.isfinite(optimum):
        handles.append(ax.axhline(optimum, color="black", linestyle="--", linewidth=1.0))
        labels.append(f"exact optimum {optimum:,.2f} m")
    if handles:
        ax.legend(handles, labels, fontsize="small")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, axis="y", alpha=0.3)
    return figure


def ecdf_plot(histories: Mapping[str, Sequence], targets: Sequence[float], title: str = "", ax=None):
    """Fixed-target view (the ECDF of running times, as COCO and IOHanalyzer draw it): for
    each algorithm, the share of (run, target) pairs whose best length has reached the target
    by a number of evaluations, against those evaluations (log scale). ``histories`` maps each
    algorithm to its runs' :class:`~uavplan.solvers.result.History`."""
    figure, ax = _axes(ax, figsize=(8.0, 4.2))
    for colour, (name, runs) in zip(_COLOURS, histories.items()):
        hits = [float(history.evaluations[reached[0]])
                for history in runs for target in targets
                for reached in [np.flatnonzero(np.asarray(history.best_length, dtype=float) <= target)]
                if reached.size]
        pairs = len(runs) * len(targets)
        if not pairs:
            continue
        hits = np.sort(np.asarray(hits))
        last = max((float(history.evaluations[-1]) for history in runs if len(history)), default=1.0)
        x = np.concatenate([[max(1.0, hits[0] if hits.size else last)], hits, [last]])
        y = np.concatenate([[0.0], np.arange(1, hits.size + 1) / pairs, [hits.size / pairs]])
        ax.step(x, y, where="post", color=colour, label=name)
    ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("share of (run, target) pairs reached")
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return figure


def route_geometry(instance, route: Sequence[int], samples_per_arc: int = 24):
    """Pieces of a flown route for drawing: a list of ``(kind, points)`` with kind ``"arc"`` or
    ``"straight"`` and points an (m, 3) array (see :func:`uavplan.flight.leg_geometries`)."""
    from .flight import leg_geometries
    from .route import route_indices

    pieces = []
    for leg in leg_geometries(instance, route_indices(instance, route)):
        if leg.has_arc:
            steps = np.linspace(0.0, leg.turn_angle, max(2, int(samples_per_arc * leg.turn_angle / math.pi) + 2))
            arc = np.array([leg.arc_point(angle) for angle in steps])
            pieces.append(("arc", arc))
            pieces.append(("straight", np.vstack([arc[-1], leg.end])))
        else:
            pieces.append(("straight", np.vstack([leg.start, leg.end])))
    return pieces


def flight_plot(instance, route: Sequence[int], planned: np.ndarray, flown: np.ndarray, title: str = ""):
    """A mission's planned path against the flown track: top view (x, y) and height against the
    distance flown, with the route's points marked (V and H in two colours).

    ``planned`` is the mission's polyline and ``flown`` the track, both (n, 3) local metres."""
    plt = _pyplot()
    planned, flown = np.asarray(planned, dtype=float), np.asarray(flown, dtype=float)
    figure, (top, side) = plt.subplots(2, 1, figsize=(8.0, 7.0), layout="constrained",
                                       gridspec_kw={"height_ratios": (2, 1)})
    top.plot(planned[:, 0], planned[:, 1], color=_COLOURS[0], linewidth=1.2, label="planned")
    top.plot(flown[:, 0], flown[:, 1], color=_COLOURS[1], linewidth=0.9, linestyle="--", label="flown")
    indices = [instance.index_of(point) for point in route]
    for kind, colour, label in ((1, _COLOURS[2], "V point"), (2, _COLOURS[3], "H point")):
        chosen = [index for index in indices if instance.kinds[index] == kind]
        if chosen:
            top.scatter(instance.coordinates[chosen, 0], instance.coordinates[chosen, 1], s=18, color=colour,
                        zorder=3, label=label)
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(loc="best", fontsize=8)
    top.set_title(title or "planned and flown")
    along_planned = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(planned, axis=0), axis=1))])
    along_flown = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(flown, axis=0), axis=1))])
    side.plot(along_planned / 1000.0, planned[:, 2], color=_COLOURS[0], linewidth=1.2, label="planned")
    side.plot(along_flown / 1000.0, flown[:, 2], color=_COLOURS[1], linewidth=0.9, linestyle="--", label="flown")
    side.set_xlabel("distance along the path (km)")
    side.set_ylabel("z (m)")
    return figure


def route_plot_3d(instance, route: Sequence[int], title: str = "", show_field: bool = True, ax=None):
    """The route in 3-D: start, end, V and H points in two colours, straight pieces and
    turning arcs in two colours, and the A-B line."""
    from .instance import KIND_H, KIND_V

    plt = _pyplot()
    if ax is None:
        figure = plt.figure(figsize=(8.0, 6.0), layout="constrained")
        ax = figure.add_subplot(projection="3d")
    else:
        figure = ax.figure
    coordinates = instance.coordinates / 1000.0
    kinds = instance.kinds
    if show_field:
        for kind, colour, label in ((KIND_V, "#1f77b4", "V points"), (KIND_H, "#ff7f0e", "H points")):
            mask = kinds == kind
            ax.scatter(*coordinates[mask].T, s=4, color=colour, alpha=0.35, label=label)
    a, b = coordinates[instance.a_index], coordinates[instance.b_index]
    ax.plot(*np.vstack([a, b]).T, color="grey", linestyle=":", linewidth=1.0, label="A-B line")
    drawn = set()
    for kind, points in route_geometry(instance, route):
        colour = "#d62728" if kind == "arc" else "#2ca02c"
        label = ("turning arcs" if kind == "arc" else "straight pieces") if kind not in drawn else None
        drawn.add(kind)
        ax.plot(*(points / 1000.0).T, color=colour, linewidth=2.0 if kind == "arc" else 1.4, label=label)
    on_route = np.array([instance.index_of(point) for point in route])
    unreliable = on_route[instance.unreliable[on_route]]
    if unreliable.size:  # a ring around each unreliable correction of the route
        ax.scatter(*coordinates[unreliable].T, s=190, facecolors="none", edgecolors="#9467bd", linewidths=1.6,
                   depthshade=False, label=f"unreliable (succeeds with p = {instance.p_success:g})")
    for kind, colour, marker, _, label in _route_markers():
        chosen = on_route[kinds[on_route] == kind]
        if kind in (KIND_V, KIND_H):
            ax.scatter(*coordinates[chosen].T, s=36, color=colour, marker=marker, edgecolor="black",
                       depthshade=False, label=label)
        else:
            ax.scatter(*coordinates[chosen].T, s=80 if marker == "o" else 90, color=colour, marker=marker,
                       label=label, depthshade=False)
    if arcs_too_small(instance):
        ax.text2D(0.0, 0.0, f"turning arcs (R = {instance.turn_radius:g} m) too small to see at this scale",
                  transform=ax.transAxes, fontsize="x-small", color="#d62728")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_zlabel("z (km)")
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", fontsize="x-small")
    return figure


#: Route points on both views: (kind, colour, PNG marker, plotly marker, label).
def _route_markers():
    from .instance import KIND_A, KIND_B, KIND_H, KIND_V

    return ((KIND_V, "#1f77b4", "^", "diamond", "V correction on route"),
            (KIND_H, "#ff7f0e", "s", "square", "H correction on route"),
            (KIND_A, "black", "o", "circle", "A (start)"),
            (KIND_B, "black", "*", "cross", "B (end)"))


def arcs_too_small(instance) -> bool:
    """Whether the turning arcs are under a pixel or so at the scale of the whole field."""
    if not instance.flight.turning:
        return False
    extent = float(np.max(np.ptp(instance.coordinates, axis=0)))
    return instance.turn_radius < 0.01 * extent


def route_figure_plotly(instance, route: Sequence[int], title: str = ""):
    """An interactive 3-D view of the route (a plotly Figure), with the PNG's colours and
    markers; where the turning arcs are too small to see at the field's scale, a note says so
    (zoom in: they are drawn)."""
    import plotly.graph_objects as go

    from .instance import KIND_H, KIND_V

    coordinates = instance.coordinates / 1000.0
    kinds = instance.kinds
    traces = []
    for kind, colour, name in ((KIND_V, "#1f77b4", "V points"), (KIND_H, "#ff7f0e", "H points")):
        mask = kinds == kind
        ids = instance.ids[mask]
        traces.append(go.Scatter3d(x=coordinates[mask, 0], y=coordinates[mask, 1], z=coordinates[mask, 2],
                                   mode="markers", marker=dict(size=2, color=colour, opacity=0.5), name=name,
                                   text=[f"id {i}" for i in ids], hoverinfo="text"))
    a, b = coordinates[instance.a_index], coordinates[instance.b_index]
    traces.append(go.Scatter3d(x=[a[0], b[0]], y=[a[1], b[1]], z=[a[2], b[2]], mode="lines",
                               line=dict(color="grey", dash="dot"), name="A-B line"))
    for kind in ("straight", "arc"):
        xs, ys, zs = [], [], []
        for piece_kind, points in route_geometry(instance, route):
            if piece_kind == kind:
                points = points / 1000.0
                xs += list(points[:, 0]) + [None]
                ys += list(points[:, 1]) + [None]
                zs += list(points[:, 2]) + [None]
        if xs:
            traces.append(go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", name="turning arcs" if kind == "arc" else
                                       "straight pieces", line=dict(color="#d62728" if kind == "arc" else "#2ca02c",
                                                                    width=6 if kind == "arc" else 4)))
    on_route = np.array([instance.index_of(point) for point in route])
    for kind, colour, _, symbol, label in _route_markers():
        chosen = on_route[kinds[on_route] == kind]
        if chosen.size:
            traces.append(go.Scatter3d(
                x=coordinates[chosen, 0], y=coordinates[chosen, 1], z=coordinates[chosen, 2], mode="markers+text",
                marker=dict(size=6 if kind in (KIND_V, KIND_H) else 8, color=colour, symbol=symbol,
                            line=dict(color="black", width=1)),
                name=label, text=[str(int(instance.ids[index])) for index in chosen], textposition="top center"))
    unreliable = on_route[instance.unreliable[on_route]]
    if unreliable.size:
        traces.append(go.Scatter3d(
            x=coordinates[unreliable, 0], y=coordinates[unreliable, 1], z=coordinates[unreliable, 2], mode="markers",
            marker=dict(size=11, color="rgba(0,0,0,0)", symbol="circle-open", line=dict(color="#9467bd", width=3)),
            name=f"unreliable (succeeds with p = {instance.p_success:g})"))
    figure = go.Figure(traces)
    figure.update_layout(title=title, scene=dict(xaxis_title="x (km)", yaxis_title="y (km)", zaxis_title="z (km)"),
                         margin=dict(l=0, r=0, t=40, b=30))
    if arcs_too_small(instance):
        figure.add_annotation(
            text=(f"turning arcs (R = {instance.turn_radius:g} m) are too small to see at this scale: zoom in "
                  f"(scroll) near a route point to see them"),
            xref="paper", yref="paper", x=0.0, y=0.0, xanchor="left", yanchor="top", showarrow=False,
            font=dict(size=12, color="#d62728"))
    return figure


#: Figure file types by extension (matplotlib's writers that need nothing beyond its own dependencies).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff")


def figure_suffix(path, what: str = "--out") -> str:
    """The figure type of ``path`` by its extension; a device or FIFO without one gets PNG.

    Raises
    ------
    OutputError
        An extension that is not a figure type.
    """
    import os
    import stat
    from pathlib import Path

    from .errors import OutputError

    suffix = Path(path).suffix.lower()
    if suffix in FIGURE_SUFFIXES:
        return suffix
    try:
        special = not stat.S_ISREG(os.stat(path).st_mode) and not stat.S_ISDIR(os.stat(path).st_mode)
    except OSError:
        special = False
    if special and not suffix:
        return ".png"
    raise OutputError(f"{what}: {path}: not a figure type {suffix or '(no extension)'}; use one of "
                      f"{', '.join(FIGURE_SUFFIXES)}")


def save_figure(figure, path, what: str = "--out") -> None:
    """Save a matplotlib figure atomically and close it (the type follows the extension;
    ``what`` names the option in an error)."""
    from .formats.safe_write import output_file

    plt = _pyplot()
    try:
        with output_file(path, suffix=figure_suffix(path, what), what=what) as temporary:
            figure.savefig(temporary, dpi=130)
    finally:
        plt.close(figure)
