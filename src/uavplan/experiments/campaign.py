"""Campaign definitions: instances x algorithms x seeds, from a TOML file or CLI flags.

A campaign file::

    name = "paper-dataset1"
    seeds = 30                 # runs per instance and algorithm, paired across algorithms
    root_seed = 2019           # seeds are numpy.random.SeedSequence(root_seed).spawn(seeds)

    [[instances]]
    file = "gmcm2019-1"        # a packaged dataset, a benchmark library name, or a path relative to this file
    preset = "gmcm2019-1"      # or limits = [a1, a2, b1, b2, theta, delta]
    turn_radius = 0.0          # optional, metres
    max_climb = 10.0           # optional: climb and descent limits, degrees (default none)
    max_descent = 10.0

    [[instances]]
    label = "dense-1000"
    generate = { points = 1000, seed = 1, layout = "box" }

    [[algorithms]]
    name = "ga"

    [[algorithms]]
    name = "gavns"
    generations = 500          # any setting of the algorithm's config

Seed k of a campaign is the same for every instance and algorithm (paired runs), derived
from the root seed only, so results do not depend on worker count or order.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..formats.files import read_bytes
from ..instance import Instance
from ..seeds import ROOT_SEED
from .store import RunKey  # the store names runs; campaigns make their keys

__all__ = ["seed_values", "packaged_campaigns", "InstanceSpec", "AlgorithmSpec", "CampaignSpec", "load_campaign",
           "campaign_from_flags", "RunKey"]

_INSTANCE_KEYS = {"label", "file", "preset", "limits", "generate", "turn_radius", "approximate_turns",
                  "initial_heading", "p_success", "fail_residual", "max_climb", "max_descent"}
_GENERATE_KEYS = {"points", "seed", "layout", "box", "unreliable_share", "preset", "v_share"}
_CAMPAIGN_KEYS = {"name", "seeds", "root_seed", "instances", "algorithms", "exact_reference", "turn_radius",
                  "max_climb", "max_descent"}


def seed_values(root_seed: int, count: int) -> list[int]:
    """The seeds of ``count`` paired runs: ``SeedSequence(root_seed).spawn(count)[k]`` as a
    32-bit integer, the seed of run k's ``numpy.random.default_rng``. ``uavplan compare`` and
    campaigns use this one scheme, so the same root seed gives the same runs in both."""
    children = np.random.SeedSequence(root_seed).spawn(count)
    return [int(child.generate_state(1, dtype=np.uint32)[0]) for child in children]


@dataclass(frozen=True)
class InstanceSpec:
    """One instance of a campaign: a file with its limits, or a generated field."""

    label: str
    file: str | None = None
    preset: str | None = None
    limits: tuple[float, ...] | None = None
    generate: tuple[tuple[str, Any], ...] | None = None
    turn_radius: float = 0.0
    approximate_turns: bool = False
    initial_heading: tuple[float, float, float] | None = None
    p_success: float = 0.8
    fail_residual: float = 5.0
    max_climb: float | None = None
    max_descent: float | None = None

    def as_dict(self) -> dict:
        data = {"label": self.label, "file": self.file, "preset": self.preset,
                "limits": list(self.limits) if self.limits else None,
                "generate": dict(self.generate) if self.generate else None, "turn_radius": self.turn_radius,
                "approximate_turns": self.approximate_turns,
                "initial_heading": list(self.initial_heading) if self.initial_heading else None,
                "p_success": self.p_success, "fail_residual": self.fail_residual,
                "max_climb": self.max_climb, "max_descent": self.max_descent}
        return {key: value for key, value in data.items() if value is not None}

    def load(self) -> Instance:
        """Read or generate the field, with its limits and flight model."""
        from ..formats import load_instance
        from ..instance import Limits, preset
        from .generate import generate_field

        limits = Limits(*self.limits) if self.limits else (preset(self.preset) if self.preset else None)
        if self.file is not None:
            from ..library import library_field

            instance = library_field(self.file)  # a benchmark library name
            if instance is None:
                instance = load_instance(self.file, limits)
            elif limits is not None:
                instance = instance.with_options(limits=limits)
        else:
            options = dict(self.generate or ())
            generate_preset = options.pop("preset", None)
            if limits is None and generate_preset:
                limits = preset(generate_preset)
            if "box" in options:
                options["box"] = tuple(options["box"])
            instance = generate_field(limits=limits, **options).instance
        return instance.with_options(name=self.label, turn_radius=self.turn_radius,
                                     approximate_turns=self.approximate_turns, initial_heading=self.initial_heading,
                                     p_success=self.p_success, fail_residual=self.fail_residual,
                                     max_climb=self.max_climb, max_descent=self.max_descent)


@dataclass(frozen=True)
class AlgorithmSpec:
    """One algorithm of a campaign with its settings."""

    label: str
    name: str
    settings: tuple[tuple[str, Any], ...] = ()

    def config(self):
        from ..errors import ConfigError
        from ..solvers import make_config, solver

        settings = dict(self.settings)
        objective = settings.pop("objective", None) or solver(self.name).default_objective()
        if solver(self.name).result_type(objective) != "route":  # as the registry declares
            raise ConfigError(f"{self.label}: a campaign stores routes; {self.name} gives a policy (a decision tree): "
                              f"solve it with uavplan solve --objective adaptive")
        return make_config(self.name, objective=objective, **settings)

    @property
    def settings_json(self) -> str:
        """Every setting of the config (defaults included), canonical JSON."""
        return json.dumps({"algorithm": self.name, **self.config().identity()}, sort_keys=True)

    @property
    def settings_hash(self) -> str:
        return hashlib.sha256(self.settings_json.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    seeds: int
    root_seed: int
    instances: tuple[InstanceSpec, ...]
    algorithms: tuple[AlgorithmSpec, ...]
    exact_reference: bool = True
    source: str | None = None
    overrides: tuple[tuple[str, Any], ...] = ()

    def seed_values(self) -> list[int]:
        """Seed k of every run (see :func:`seed_values`)."""
        return seed_values(self.root_seed, self.seeds)

    def as_dict(self) -> dict:
        return {"name": self.name, "seeds": self.seeds, "root_seed": self.root_seed,
                "exact_reference": self.exact_reference,
                "instances": [spec.as_dict() for spec in self.instances],
                "algorithms": [{"label": a.label, "name": a.name, **dict(a.settings)} for a in self.algorithms],
                **({"overrides": dict(self.overrides)} if self.overrides else {})}

    @property
    def total_runs(self) -> int:
        return self.seeds * len(self.instances) * len(self.algorithms)

    def with_overrides(self, seeds: int | None = None, root_seed: int | None = None, name: str | None = None,
                       turn_radius: float | None = None, settings: dict | None = None,
                       max_climb: float | None = None, max_descent: float | None = None) -> "CampaignSpec":
        """The campaign with values given beside it (command-line flags) in place of its own:
        ``settings`` apply to the metaheuristics only. The overrides are recorded (``overrides``
        in :meth:`as_dict`), so the store says how the campaign was run.

        Raises
        ------
        ConfigError
            A value out of range, or metaheuristic settings for a campaign without one.
        """
        from dataclasses import replace

        from ..config import MAX_SEEDS, check_count
        from ..solvers import solver

        changes, recorded = {}, dict(self.overrides)
        if seeds is not None:
            changes["seeds"] = recorded["seeds"] = check_count(seeds, "--seeds", 1, MAX_SEEDS)
        if root_seed is not None:
            changes["root_seed"] = recorded["root_seed"] = check_count(root_seed, "--seed", 0)
        if name is not None:
            if not name.strip():
                raise ConfigError("--name is empty")
            changes["name"] = recorded["name"] = name
        if turn_radius is not None:
            if not math.isfinite(turn_radius) or turn_radius < 0:
                raise ConfigError(f"--turn-radius must be a non-negative number of metres, got {turn_radius}")
            changes["instances"] = tuple(replace(item, turn_radius=float(turn_radius)) for item in self.instances)
            recorded["turn_radius"] = float(turn_radius)
        for key, value in (("max_climb", max_climb), ("max_descent", max_descent)):
            if value is None:
                continue
            _path_angle(value, f"--{key.replace('_', '-')}")
            changes["instances"] = tuple(replace(item, **{key: float(value)})
                                         for item in changes.get("instances", self.instances))
            recorded[key] = float(value)
        if settings:
            targets = [a for a in self.algorithms if not solver(a.name).exact]
            if not targets:
                flag = "--" + next(iter(settings)).replace("_", "-")
                raise ConfigError(f"{flag} sets a metaheuristic, and the campaign runs none (only exact)")
            taken = {a.name: solver(a.name).config_class().settings() for a in targets}
            for key in settings:
                if not any(key in names for names in taken.values()):
                    raise ConfigError(f"--{key.replace('_', '-')}: none of {', '.join(taken)} takes it")
            algorithms = []
            for algorithm in self.algorithms:
                if algorithm in targets:  # each takes the settings it has (a plug-in may have none)
                    own = {key: value for key, value in settings.items() if key in taken[algorithm.name]}
                    merged = {**dict(algorithm.settings), **own}
                    algorithm = AlgorithmSpec(algorithm.label, algorithm.name, tuple(sorted(merged.items())))
                    algorithm.config()  # checked now, not in a worker
                algorithms.append(algorithm)
            changes["algorithms"] = tuple(algorithms)
            # applies_to: the algorithms that take any of them; taken_by: who takes each one
            recorded["settings"] = {**recorded.get("settings", {}), **settings,
                                    "applies_to": [a.label for a in targets],
                                    "taken_by": {key: [a.label for a in targets if key in taken[a.name]]
                                                 for key in settings}}
        if not changes:
            return self
        return replace(self, **changes, overrides=tuple(recorded.items()))


def _fail(where: str, message: str) -> None:
    raise ConfigError(f"{where}: {message}")


def _number(value, where: str, name: str, low: float | None = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _fail(where, f"{name} must be a number, got {value!r}")
    if low is not None and value < low:
        _fail(where, f"{name} must be >= {low}, got {value!r}")
    return float(value)


def _path_angle(value, where: str, name: str | None = None) -> float | None:
    """A climb or descent limit (degrees above 0 and below 90), or None for none."""
    if value is None:
        return None
    label = f"{where}: {name}" if name else where
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and 0 < value < 90):
        raise ConfigError(f"{label} must be a flight-path angle in degrees above 0 and below 90, got {value!r}")
    return float(value)


def _limits_label(climb: float | None, descent: float | None) -> str:
    if climb is None and descent is None:
        return ""
    if climb == descent:
        return f"-limits{climb:g}"
    return "".join(f"-{name}{value:g}" for name, value in (("climb", climb), ("descent", descent)) if value is not None)


def _instance_spec(data: dict, where: str, base: Path, default_radius: float,
                   default_limits: tuple[float | None, float | None] = (None, None)) -> InstanceSpec:
    from ..instance import PRESETS

    if not isinstance(data, dict):
        _fail(where, "must be a table")
    unknown = set(data) - _INSTANCE_KEYS
    if unknown:
        _fail(where, f"unknown key {sorted(unknown)[0]!r} (known: {', '.join(sorted(_INSTANCE_KEYS))})")
    if ("file" in data) == ("generate" in data):
        _fail(where, "needs exactly one of file = \"...\" or generate = { points = ..., seed = ... }")
    preset = data.get("preset")
    if preset is not None and preset not in PRESETS:
        _fail(where, f"unknown preset {preset!r} (known: {', '.join(sorted(PRESETS))})")
    limits = data.get("limits")
    if limits is not None:
        if not isinstance(limits, list) or len(limits) != 6:
            _fail(where, "limits must be [alpha1, alpha2, beta1, beta2, theta, delta]")
        limits = tuple(_number(v, where, "limits entry") for v in limits)
    radius = _number(data.get("turn_radius", default_radius), where, "turn_radius")
    climb = _path_angle(data.get("max_climb", default_limits[0]), where, "max_climb")
    descent = _path_angle(data.get("max_descent", default_limits[1]), where, "max_descent")
    heading = data.get("initial_heading")
    if heading is not None:
        if not isinstance(heading, list) or len(heading) != 3:
            _fail(where, "initial_heading must be [x, y, z]")
        heading = tuple(_number(v, where, "initial_heading entry", None) for v in heading)
    file = generate = None
    if "file" in data:
        if not isinstance(data["file"], str):
            _fail(where, "file must be a path string")
        from ..datasets import DATASETS

        path = Path(data["file"])
        file = str(path if path.is_absolute() else (base / path).resolve())
        if not Path(file).is_file():
            from ..library import names as library_names

            if data["file"] not in DATASETS and data["file"] not in library_names():
                _fail(where, f"file {data['file']!r} not found (resolved to {file}; packaged datasets: "
                             f"{', '.join(DATASETS)})")
            file = data["file"]
        label = data.get("label") or Path(file).stem
    else:
        options = data["generate"]
        if not isinstance(options, dict):
            _fail(where, "generate must be a table like { points = 1000, seed = 1 }")
        unknown = set(options) - _GENERATE_KEYS
        if unknown:
            _fail(where, f"generate: unknown key {sorted(unknown)[0]!r} (known: {', '.join(sorted(_GENERATE_KEYS))})")
        if "points" not in options:
            _fail(where, "generate needs points = N")
        generate = tuple(sorted((key, tuple(value) if isinstance(value, list) else value)
                                for key, value in options.items()))
        label = data.get("label") or f"{options.get('layout', 'box')}-{options['points']}-seed{options.get('seed', 2019)}"
    if radius:
        label = data.get("label") or f"{label}@R{radius:g}"
    if climb is not None or descent is not None:  # dataset1@limits10, dataset1@R200-limits10
        suffix = _limits_label(climb, descent)
        label = data.get("label") or (f"{label}{suffix}" if radius else f"{label}@{suffix[1:]}")
    return InstanceSpec(label=str(label), file=file, preset=preset, limits=limits, generate=generate,
                        turn_radius=radius, approximate_turns=bool(data.get("approximate_turns", False)),
                        initial_heading=heading, p_success=_number(data.get("p_success", 0.8), where, "p_success"),
                        fail_residual=_number(data.get("fail_residual", 5.0), where, "fail_residual"),
                        max_climb=climb, max_descent=descent)


def _algorithm_spec(data: dict, where: str) -> AlgorithmSpec:
    from ..solvers.registry import solver, solver_names

    if not isinstance(data, dict) or "name" not in data:
        _fail(where, f"needs name = one of {', '.join(solver_names(plugins=True))}")
    name = data["name"]
    try:
        solver(name)  # built-in, entry-point plug-in or module:function
    except ConfigError as error:
        _fail(where, str(error))
    settings = tuple(sorted((key, value) for key, value in data.items() if key not in ("name", "label")))
    spec = AlgorithmSpec(label=str(data.get("label", name)), name=name, settings=settings)
    try:
        spec.config()
    except ConfigError as error:
        _fail(where, str(error))
    return spec


def _campaign(data: dict, source: str, base: Path) -> CampaignSpec:
    unknown = set(data) - _CAMPAIGN_KEYS
    if unknown:
        _fail(source, f"unknown key {sorted(unknown)[0]!r} (known: {', '.join(sorted(_CAMPAIGN_KEYS))})")
    from ..config import MAX_SEEDS, check_count

    try:
        seeds = check_count(data.get("seeds", 10), "seeds", 1, MAX_SEEDS)
    except ConfigError as error:
        _fail(source, str(error))
    reference = data.get("exact_reference", True)
    if not isinstance(reference, bool):
        _fail(source, f"exact_reference must be true or false, got {reference!r}")
    root = data.get("root_seed", ROOT_SEED)
    if isinstance(root, bool) or not isinstance(root, int) or root < 0:
        _fail(source, f"root_seed must be a non-negative integer, got {root!r}")
    radius = data.get("turn_radius", 0.0)
    default_limits = (_path_angle(data.get("max_climb"), source, "max_climb"),
                      _path_angle(data.get("max_descent"), source, "max_descent"))
    instances = data.get("instances")
    algorithms = data.get("algorithms")
    if not instances or not isinstance(instances, list):
        _fail(source, "needs at least one [[instances]] table")
    if not algorithms or not isinstance(algorithms, list):
        _fail(source, "needs at least one [[algorithms]] table")
    instance_specs = tuple(_instance_spec(item, f"{source}: instances[{k}]", base, radius, default_limits)
                           for k, item in enumerate(instances))
    algorithm_specs = tuple(_algorithm_spec(item, f"{source}: algorithms[{k}]") for k, item in enumerate(algorithms))
    for kind, labels in (("instance", [s.label for s in instance_specs]), ("algorithm", [a.label for a in algorithm_specs])):
        duplicates = sorted({label for label in labels if labels.count(label) > 1})
        if duplicates:
            _fail(source, f"{kind} label {duplicates[0]!r} appears twice; give each a distinct label")
    return CampaignSpec(name=str(data.get("name", Path(source).stem)), seeds=seeds, root_seed=root,
                        instances=instance_specs, algorithms=algorithm_specs,
                        exact_reference=reference, source=source)


def packaged_campaigns() -> dict[str, Path]:
    """The example campaigns shipped in the package, by name (``paper-dataset1`` ...)."""
    from importlib import resources

    folder = Path(str(resources.files("uavplan").joinpath("campaigns")))
    return {path.stem: path for path in sorted(folder.glob("*.toml"))}


#: Largest campaign file read (bytes).
MAX_CAMPAIGN_BYTES = 1 << 20


def load_campaign(path: str | Path) -> CampaignSpec:
    """Read a campaign TOML file, or a packaged example by name; errors name the file and the
    entry.

    Raises
    ------
    ConfigError
    """
    packaged = packaged_campaigns()
    if not Path(path).exists() and str(path) in packaged:
        path = packaged[str(path)]
    path = Path(path)
    raw = read_bytes(path, MAX_CAMPAIGN_BYTES, "campaign file", ConfigError)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: campaign file is not UTF-8 text (byte {error.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML ({error})") from None
    return _campaign(data, str(path), path.resolve().parent)


def campaign_from_flags(name: str, instances: list[str], algorithms: list[str], seeds: int, root_seed: int,
                        turn_radius: float, settings: dict, max_climb: float | None = None,
                        max_descent: float | None = None) -> CampaignSpec:
    """A campaign from CLI flags: ``--instance FILE[:PRESET]`` and ``--algorithm NAME``."""
    items = []
    for text in instances:
        file, _, preset = text.partition(":") if not Path(text).is_file() else (text, "", "")
        entry = {"file": file}
        if preset:
            entry["preset"] = preset
        items.append(entry)
    data = {"name": name, "seeds": seeds, "root_seed": root_seed, "turn_radius": turn_radius,
            "instances": items, "algorithms": [{"name": a} for a in algorithms]}
    for key, value in (("max_climb", max_climb), ("max_descent", max_descent)):
        if value is not None:
            data[key] = _path_angle(value, f"--{key.replace('_', '-')}")
    spec = _campaign(data, "command line", Path.cwd())
    if not settings:
        return spec
    # Metaheuristic settings go to the metaheuristics only (an exact run among them takes none).
    overridden = spec.with_overrides(settings=settings)
    return CampaignSpec(spec.name, spec.seeds, spec.root_seed, spec.instances, overridden.algorithms,
                        spec.exact_reference, spec.source)
