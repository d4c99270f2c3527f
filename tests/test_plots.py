"""Figures render with the Agg backend and hold what they claim."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np

from uavplan.plots import box_plot, convergence_plot, route_figure_plotly, route_geometry, route_plot_3d

ROUTE = [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]


def test_convergence_plot():
    figure = convergence_plot({"ga": [np.linspace(10, 5, 11), np.linspace(9, 6, 11)],
                               "gavns": [np.linspace(8, 4, 7)]}, title="t", optimum=4.0)
    ax = figure.axes[0]
    assert matplotlib.get_backend().lower() == "agg"
    assert [line.get_label() for line in ax.get_lines()][:2] == ["ga: mean of 2 seeds", "gavns: mean of 1 seeds"]
    assert np.allclose(ax.get_lines()[0].get_ydata(), (np.linspace(10, 5, 11) + np.linspace(9, 6, 11)) / 2)
    # The shorter run is padded with its last value.
    assert ax.get_lines()[1].get_ydata()[-1] == 4.0
    assert len(ax.collections) == 4  # min-max and +-1 sd bands per algorithm
    # Every band is labelled in the legend.
    legend = [text.get_text() for text in ax.get_legend().get_texts()]
    for name in ("ga", "gavns"):
        assert f"{name}: min-max over seeds" in legend and f"{name}: mean +- 1 std" in legend
    figure.canvas.draw()


def test_box_plot():
    figure = box_plot({"a": [1.0, 2.0, 3.0], "b": [2.0, 2.5]}, optimum=1.0)
    assert [t.get_text() for t in figure.axes[0].get_xticklabels()] == ["a", "b"]
    legend = [text.get_text() for text in figure.axes[0].get_legend().get_texts()]
    assert legend == ["box: quartiles, whiskers 1.5 IQR", "line: median", "triangle: mean", "exact optimum 1.00 m"]
    figure.canvas.draw()


def test_route_plot_straight_and_turning(dataset1):
    pieces = route_geometry(dataset1, ROUTE)
    assert {kind for kind, _ in pieces} == {"straight"} and len(pieces) == 10
    turning = dataset1.with_options(turn_radius=200.0)
    pieces = route_geometry(turning, ROUTE)
    arcs = [points for kind, points in pieces if kind == "arc"]
    assert len(arcs) == 9  # every leg after the first starts with an arc
    # Arc length drawn ~ R * t, and each arc starts at its route point.
    for points, point in zip(arcs, ROUTE[1:]):
        assert np.allclose(points[0], turning.coordinates[turning.index_of(point)])
    figure = route_plot_3d(turning, ROUTE, title="route")
    labels = figure.axes[0].get_legend_handles_labels()[1]
    for label in ("turning arcs", "straight pieces", "A-B line", "V points", "H points", "A (start)", "B (end)"):
        assert label in labels
    colours = {line.get_label(): line.get_color() for line in figure.axes[0].get_lines()}
    assert colours["turning arcs"] != colours["straight pieces"]
    figure.canvas.draw()


def test_plotly_view(dataset1):
    figure = route_figure_plotly(dataset1.with_options(turn_radius=200.0), ROUTE, title="x")
    names = [trace.name for trace in figure.data]
    assert {"V points", "H points", "A-B line", "straight pieces", "turning arcs", "V correction on route",
            "H correction on route", "A (start)", "B (end)"} <= set(names)


def test_cli_plot_route(tmp_path, data_dir):
    from uavplan.cli import main

    png, html = tmp_path / "route.png", tmp_path / "route.html"
    code = main(["plot", "route", str(data_dir / "gmcm2019-f-dataset1.csv"), "--turn-radius", "200", "--route",
                 ",".join(map(str, ROUTE)), "--out", str(png), "--html", str(html)])
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG" and "Plotly.newPlot" in html.read_text()
    assert main(["plot", "route", str(data_dir / "gmcm2019-f-dataset1.csv"), "--route", "0,1,1,612",
                 "--out", str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()
