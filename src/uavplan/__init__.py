"""uavplan: route planning for a UAV through a 3-D field of positioning-error correction points.

The main entry points:

- :func:`load_instance` reads a field (CSV, the official XLSX, or a packaged dataset by name);
- :func:`evaluate_route` evaluates a route exactly;
- :func:`solve` runs any registered algorithm (``exact`` by default: proven optima);
- :func:`export_mission` writes a route as a mission (.plan, .waypoints, .geojson, .kml);
- :func:`plot_route` draws a route in 3-D;
- ``uavplan`` on the command line does all of it.

Names are loaded on first use, so ``import uavplan`` is cheap.

Examples
--------
>>> import uavplan
>>> field = uavplan.load_instance("gmcm2019-1")
>>> result = uavplan.solve(field)
>>> result
Result(exact, length: 103,516.89 m, 9 corrections, proven optimal, success probability 0.512)
>>> uavplan.solve(field, objective="corrections").corrections
8
>>> round(uavplan.solve(field, algorithm="gavns+", seed=1, generations=50).length, 2)
103516.89
"""

from __future__ import annotations

from .version import __version__

from typing import Any

__all__ = [
    "__version__",
    "Instance",
    "Limits",
    "PRESETS",
    "Result",
    "load_instance",
    "evaluate_route",
    "solve",
    "export_mission",
    "plot_route",
    "plot_convergence",
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ResultError",
    "ConfigError",
    "OutputError",
]

def __getattr__(name: str):
    # Loaded on first use, so that "import uavplan" (and "uavplan --help") stays cheap.
    if name in ("Instance", "Limits", "PRESETS"):
        from . import instance as module
    elif name == "Result":
        from .solvers import result as module
    elif name == "evaluate_route":
        from . import route as module
    elif name in ("UavplanError", "InstanceError", "RouteError", "ResultError", "ConfigError", "OutputError"):
        from . import errors as module
    else:
        raise AttributeError(f"module 'uavplan' has no attribute {name!r}")
    return getattr(module, name)


def __dir__():
    return sorted(set(globals()) | set(__all__))


def load_instance(path, limits=None, preset: str | None = None, origin=None, altitude: str | None = None):
    """Read a field: a ``.csv``, ``.xlsx`` or ``.json`` file, an official dataset's name
    (``gmcm2019-1``), or a benchmark library instance's name (``small-box200-u0-s2``; see
    ``uavplan library list``), as every command's FILE. The arguments are
    :func:`uavplan.formats.load.load_instance`'s; a path that exists wins over a name.

    Raises
    ------
    InstanceError
        A missing or unreadable file, an unknown file type, or a problem in its content.

    Examples
    --------
    >>> import uavplan
    >>> uavplan.load_instance("gmcm2019-2").n
    327
    >>> uavplan.load_instance("small-box200-u0-s2").n > 2
    True
    """
    from .formats.load import load_instance as load

    if isinstance(path, str):
        from .library import library_field

        field = library_field(path)
        if field is not None:
            from .formats.limits import limits_from
            from .formats.load import _origin

            chosen = limits_from(limits, preset)
            if chosen is not None:
                field = field.with_options(limits=chosen, limits_origin="given")
            placed = _origin(origin, altitude)
            return field.with_options(origin=placed) if placed is not None else field
    return load(path, limits, preset, origin, altitude)


def solve(instance, algorithm: str = "exact", *, objective: str | None = None, seed: int | None = None,
          config: Any = None, progress=None, **settings):
    """Solve ``instance`` with a registered algorithm.

    Parameters
    ----------
    instance : Instance
    algorithm : str
        ``exact`` (default), ``gavns``, ``ga``, ``gavns+`` or a registered plug-in.
    objective : str, optional
        One of :data:`uavplan.objectives.OBJECTIVES` (default ``length``, or the config's).
    seed : int, optional
        Seed of the run's ``numpy.random.default_rng`` (metaheuristics).
    config : config object or mapping, optional
        The algorithm's settings; ``settings`` given as keywords are merged into it.
    progress : callable, optional
        ``progress(generation, generations, best_length)`` for metaheuristics.

    Returns
    -------
    Result

    Raises
    ------
    ConfigError
        An unknown algorithm, objective or setting (named, with the known ones), a value out of
        range, or a bad seed.
    """
    from .solvers import config_for, solve as solve_with

    if settings:
        base = config.as_dict() if hasattr(config, "as_dict") else dict(config or {})
        base.update(settings)
        config = base
    return solve_with(algorithm, instance, config_for(algorithm, config, objective), seed=seed, progress=progress)


def export_mission(instance, route, path, origin=None, arc_tolerance: float = 1.0):
    """Write ``route`` as a mission file for a flight controller or a map, the format by the
    extension of ``path`` (QGroundControl ``.plan``, MAVLink ``.waypoints``, ``.geojson``,
    ``.kml``); the same as ``uavplan solve --export``. Returns the
    :class:`~uavplan.formats.missions.Mission` written.

    Parameters
    ----------
    instance : Instance
    route : sequence of int
        Point ids from A to B.
    path : str or path
    origin : Origin, (latitude, longitude[, height]) or "LAT,LON[,ALT]", optional
        Where the field's (0, 0, 0) lies on the Earth (default the field's own origin).
    arc_tolerance : float
        The most (m) a chord of a turning arc may stray from it.

    Raises
    ------
    InstanceError
        No origin, an unknown file type, a tolerance that would need too many waypoints.
    RouteError
        A route that is not a route of the field, or a leg that cannot be flown.
    OutputError
        ``path`` cannot be written.

    Examples
    --------
    >>> import pathlib, tempfile, uavplan
    >>> field = uavplan.load_instance("gmcm2019-1")
    >>> route = uavplan.solve(field).route
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     mission = uavplan.export_mission(field, route, pathlib.Path(folder) / "m.plan", origin=(30.5, 114.3, 50))
    >>> len(mission.points), round(mission.planned_length, 2)
    (11, 103516.89)
    """
    from .formats.missions import build_mission, mission_format, write_mission
    from .geodesy import Origin, parse_origin

    mission_format(path)  # an unknown extension is refused before anything is built
    if isinstance(origin, str):
        origin = parse_origin(origin)
    elif origin is not None and not isinstance(origin, Origin):
        origin = Origin(*origin)
    mission = build_mission(instance, route, origin, arc_tolerance)
    write_mission(path, mission)
    return mission


def plot_route(instance, route, path=None, title: str = ""):
    """Draw ``route`` in 3-D (points, straight pieces and turning arcs, unreliable points ringed),
    the figure ``uavplan plot route`` saves; with ``path``, saved there (PNG, PDF or SVG by the
    extension). Returns the matplotlib figure.

    Raises
    ------
    RouteError
        A route that is not a route of the field.
    OutputError
        ``path`` cannot be written, or its type is not one matplotlib writes here.

    Examples
    --------
    >>> import uavplan
    >>> field = uavplan.load_instance("gmcm2019-1")
    >>> figure = uavplan.plot_route(field, uavplan.solve(field).route, title="dataset 1")
    >>> figure.axes[0].get_title()
    'dataset 1'
    """
    from .plots import figure_suffix, route_plot_3d, save_figure
    from .route import evaluate_route

    if path is not None:
        figure_suffix(path)
    evaluate_route(instance, route, probability=False)  # a route of the field, checked first
    figure = route_plot_3d(instance, route, title=title)
    if path is not None:
        save_figure(figure, path)  # saved, and closed in pyplot (the figure itself stays readable)
    return figure


def plot_convergence(results, path=None, title: str = "", curve: str = "best", optimum: float | None = None):
    """Draw runs' histories (best length per generation, ``curve="mean"`` the population mean):
    the figure ``uavplan plot convergence`` and ``compare`` draw, mean over runs with its spread.
    ``results`` is a Result, a list of Results (one algorithm's seeds), or a mapping of names to
    such lists; runs without a history (or without that curve) are left out. With ``path``,
    saved there (PNG, PDF or SVG by the extension). Returns the matplotlib figure.

    Raises
    ------
    ConfigError
        ``curve`` is not best or mean, or no run has that curve to draw.
    OutputError
        ``path`` cannot be written, or its type is not one matplotlib writes here.

    Examples
    --------
    >>> import uavplan
    >>> field = uavplan.load_instance("gmcm2019-1")
    >>> runs = [uavplan.solve(field, "ga", seed=seed, generations=5) for seed in (1, 2)]
    >>> figure = uavplan.plot_convergence({"ga": runs}, title="dataset 1")
    >>> figure.axes[0].get_title()
    'dataset 1'
    """
    import numpy as np

    from .errors import ConfigError
    from .plots import convergence_plot, figure_suffix, save_figure
    from .solvers.result import Result

    if curve not in ("best", "mean"):
        raise ConfigError(f"curve must be best or mean, got {curve!r}")
    if path is not None:
        figure_suffix(path)
    if isinstance(results, Result):
        results = {results.algorithm or "run": [results]}
    elif not isinstance(results, dict):
        results = {"runs": list(results)}
    series = {}
    for name, runs in results.items():
        curves = [getattr(run.history, f"{curve}_length") for run in runs if len(run.history)]
        curves = [values for values in curves if np.isfinite(values).any()]
        if curves:
            series[name] = curves
    if not series:
        raise ConfigError(f"no run has a {curve} curve to draw (a run without a history has none)")
    figure = convergence_plot(series, title=title, optimum=optimum)
    if path is not None:
        save_figure(figure, path)
    return figure

