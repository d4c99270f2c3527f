"""Figures whose layout hid what they show: a convergence legend over the curves, front numbers
drawn over each other, route plots without their unreliable points."""

from __future__ import annotations

import numpy as np

from uavplan import load_instance, solve
from uavplan.plots import convergence_plot, front_plot, route_plot_3d


def test_the_convergence_legend_lies_beside_the_curves():
    rng = np.random.default_rng(1)
    series = {name: [np.sort(rng.uniform(1e5, 1.1e5, 500))[::-1] for _ in range(5)] for name in ("ga", "gavns")}
    figure = convergence_plot(series, title="t", optimum=1e5)
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    ax = figure.axes[0]
    legend = ax.get_legend().get_window_extent(renderer)
    assert not legend.overlaps(ax.get_window_extent(renderer))  # nothing of the data can sit under it
    assert convergence_plot({}, title="no curves").axes[0].get_legend() is None  # no empty legend


def test_front_numbers_never_overlap():
    field = load_instance("gmcm2019-2")
    front = solve(field, objective="reliability").front
    figure = front_plot([entry.length for entry in front], [entry.success_probability for entry in front],
                        "reliability")
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    boxes = [text.get_window_extent(renderer) for text in figure.axes[0].texts]
    assert len(boxes) == len(front) == 18
    assert not [(i, j) for i in range(len(boxes)) for j in range(i) if boxes[i].overlaps(boxes[j])]


def test_a_route_plot_marks_its_unreliable_points():
    field = load_instance("gmcm2019-1")
    route = solve(field).route
    figure = route_plot_3d(field, route)
    labels = [text.get_text() for text in figure.axes[0].get_legend().get_texts()]
    assert any(label.startswith("unreliable (succeeds with p = 0.8)") for label in labels)
    rings = [collection for collection in figure.axes[0].collections
             if collection.get_label().startswith("unreliable")]
    unreliable = sum(bool(field.unreliable[field.index_of(point)]) for point in route)
    assert unreliable > 0 and len(rings) == 1 and len(rings[0].get_offsets()) == unreliable


def test_a_route_plot_of_a_saved_result_names_its_objective(tmp_path):
    import argparse

    from uavplan.cli import main
    from uavplan.cli.tools import _objective_of

    saved = tmp_path / "robust.json"
    assert main(["solve", "gmcm2019-1", "--objective", "robust", "--json", str(saved), "-q"]) == 0
    assert _objective_of(argparse.Namespace(result=str(saved))) == "exact, objective robust"
    assert _objective_of(argparse.Namespace(result=None)) is None
    assert main(["plot", "route", "--result", str(saved), "--out", str(tmp_path / "r.png"), "-q"]) == 0
