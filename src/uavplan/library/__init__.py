"""A benchmark library with certificates, in the manner of TSPLIB's ``.opt.tour`` and CVRPLIB's
``.sol``: named instances in families, each with one certificate per model.

Families (:data:`FAMILIES`):

============  ==================================================================================
``official``  the competition's datasets 1 and 2 (packaged, with their official limits)
``small``     generated fields of 100 and 200 points, dense (box) and long (corridor), with 24 %
              unreliable points and without any
``medium``    1,000 points, dense and long, with unreliable points (24 % and 15 %) and without
``large``     10,000 points, dense and long, 15 % unreliable points
============  ==================================================================================

A generated instance is its recipe (points, seed, layout, box, unreliable share, preset):
the library ships recipes and certificates, not points, and regenerates the points
bit-identically (each certificate records the SHA-256 of the field's CSV text, which
:func:`verify_certificate` checks).

Models (:data:`MODELS`): ``straight`` (shortest route, straight legs), ``turn200``
(shortest route, turning radius 200 m: arc plus tangent), ``robust`` (shortest route that
arrives with probability 1 when unreliable corrections may fail) and ``reliability`` (the
exact front of arrival probability against length). ``robust`` and ``reliability`` are
certified for instances with unreliable points only. The official datasets also have
``limits10`` and ``turn200-limits10``: the shortest route with climb and descent limited to
10 degrees (:data:`PATH_LIMITS`), with straight legs and at R = 200 m.

Precision convention: every length is uavplan's evaluation in IEEE double precision of the
exact Euclidean (or arc plus tangent) leg lengths, with no rounding of distances or
coordinates. A certificate stores the length as written by Python's ``repr`` (exact double)
and to the millimetre; a check passes when a route is feasible in the model and its length is
within :data:`LENGTH_TOLERANCE` (1 mm) of the certificate's; probabilities within 1e-12.

Examples
--------
>>> from uavplan.library import library_instance, names
>>> names("official")
('gmcm2019-1', 'gmcm2019-2')
>>> library_instance("small-box100-u24-s1").recipe["points"]
100
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError

__all__ = ["FAMILIES", "MODELS", "PATH_LIMITS", "LENGTH_TOLERANCE", "PROBABILITY_TOLERANCE", "LibraryInstance",
           "library_instance", "library_instances", "names", "certificate_path", "read_certificate",
           "field_digest"]

#: Model name -> (objective, turning radius in metres).
MODELS = {"straight": ("length", 0.0), "turn200": ("length", 200.0), "robust": ("robust", 0.0),
          "reliability": ("reliability", 0.0), "limits10": ("length", 0.0), "turn200-limits10": ("length", 200.0)}
#: Model name -> (climb, descent) limits in degrees, for the models that have them.
PATH_LIMITS = {"limits10": (10.0, 10.0), "turn200-limits10": (10.0, 10.0)}
LENGTH_TOLERANCE = 1e-3
PROBABILITY_TOLERANCE = 1e-12
CERTIFICATES = Path(__file__).parent / "certificates"
FORMAT = "uavplan certificate 1"


@dataclass(frozen=True)
class LibraryInstance:
    """One named instance: a packaged dataset (``dataset``) or a generator recipe."""

    name: str
    family: str
    recipe: dict = field(default_factory=dict)
    dataset: str | None = None
    models: tuple[str, ...] = ("straight", "turn200", "robust", "reliability")

    def load(self, model: str = "straight"):
        """The instance under ``model``'s flight model (its objective is the model's)."""
        from ..experiments.generate import COMPETITION_BOX, generate_field
        from ..instance import preset

        _, radius = _model(model)
        climb, descent = PATH_LIMITS.get(model, (None, None))
        if self.dataset is not None:
            from ..formats import load_instance

            instance = load_instance(self.dataset)
        else:
            recipe = dict(self.recipe)
            scale = recipe.pop("box_scale", None)
            if scale is not None:
                recipe["box"] = tuple(side * scale for side in COMPETITION_BOX)
            instance = generate_field(limits=preset(recipe.pop("preset")), **recipe).instance
        return instance.with_options(name=self.name, turn_radius=radius, max_climb=climb, max_descent=descent)

    def as_dict(self) -> dict:
        return {"name": self.name, "family": self.family, "dataset": self.dataset, "recipe": self.recipe,
                "models": list(self.models)}


def _model(model: str) -> tuple[str, float]:
    if model not in MODELS:
        raise ConfigError(f"unknown model {model!r} (known: {', '.join(MODELS)})")
    return MODELS[model]


def _generated(family: str, layout: str, points: int, share: float, seed: int = 1) -> LibraryInstance:
    recipe: dict[str, Any] = {"points": points, "seed": seed, "layout": layout, "unreliable_share": share,
                              "preset": "gmcm2019-1"}
    if layout == "box":  # the competition's density in a box of the competition's shape
        recipe["box_scale"] = round((points / 611) ** (1 / 3), 6)
    models = ("straight", "turn200", "robust", "reliability") if share else ("straight", "turn200")
    name = f"{family}-{layout}{points}-u{round(share * 100)}-s{seed}"
    return LibraryInstance(name, family, recipe, models=models)


def _catalogue() -> dict[str, LibraryInstance]:
    official = ("straight", "turn200", "robust", "reliability", "limits10", "turn200-limits10")
    items = [LibraryInstance("gmcm2019-1", "official", dataset="gmcm2019-1", models=official),
             LibraryInstance("gmcm2019-2", "official", dataset="gmcm2019-2", models=official)]
    # fields without unreliable points take seed 2: with seed 1 they would be the same points
    items += [_generated("small", "box", 100, 0.24), _generated("small", "box", 200, 0.0, 2),
              _generated("small", "corridor", 200, 0.24), _generated("small", "corridor", 200, 0.0, 2)]
    items += [_generated("medium", "box", 1000, 0.24), _generated("medium", "box", 1000, 0.0, 2),
              _generated("medium", "corridor", 1000, 0.15), _generated("medium", "corridor", 1000, 0.0, 2)]
    items += [_generated("large", "box", 10000, 0.15), _generated("large", "corridor", 10000, 0.15)]
    return {item.name: item for item in items}


_CATALOGUE = _catalogue()
#: Family name -> what it holds.
FAMILIES = {"official": "the competition's datasets 1 and 2",
            "small": "100 and 200 points, dense and long, with and without unreliable points",
            "medium": "1,000 points, dense and long, with and without unreliable points",
            "large": "10,000 points, dense and long, 15 % unreliable points"}


def names(family: str | None = None) -> tuple[str, ...]:
    """Instance names, of one family or all."""
    if family is not None and family not in FAMILIES:
        raise ConfigError(f"unknown family {family!r} (known: {', '.join(FAMILIES)})")
    return tuple(name for name, item in _CATALOGUE.items() if family is None or item.family == family)


def library_field(name: str):
    """The straight-leg field of the library instance ``name`` (generated from its recipe), or
    None when ``name`` is not a library name or is an existing file (a path wins) or an
    official dataset (which :func:`uavplan.load_instance` reads itself)."""
    if not isinstance(name, str) or name not in _CATALOGUE or Path(name).exists():
        return None
    item = _CATALOGUE[name]
    if item.dataset is not None:
        return None
    return item.load("straight")


def library_instances(family: str | None = None) -> list[LibraryInstance]:
    return [_CATALOGUE[name] for name in names(family)]


def library_instance(name: str) -> LibraryInstance:
    """The library instance called ``name``.

    Raises
    ------
    ConfigError
        An unknown name (the message lists the families).
    """
    if name not in _CATALOGUE:
        import difflib

        close = difflib.get_close_matches(name, _CATALOGUE, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise ConfigError(f"no library instance {name!r}{hint}; list them with uavplan library list")
    return _CATALOGUE[name]


def certificate_path(name: str, model: str, folder: Path | None = None) -> Path:
    return (folder or CERTIFICATES) / f"{name}.{model}.json"


def read_certificate(name: str, model: str, folder: Path | None = None) -> dict:
    """The certificate of ``name`` under ``model``.

    Raises
    ------
    ConfigError
        No such certificate, or a file that is not one.
    """
    item = library_instance(name)
    _model(model)
    if model not in item.models:
        raise ConfigError(f"{name} has no {model} certificate (its models: {', '.join(item.models)})")
    path = certificate_path(name, model, folder)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no certificate (write them with uavplan library certify)") from None
    except (OSError, ValueError) as error:
        raise ConfigError(f"{path}: not a certificate ({error})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ConfigError(f"{path}: not a {FORMAT!r} file")
    return data


def field_digest(instance) -> str:
    """SHA-256 of the field's CSV text (coordinates in full precision, kinds, flags, limits)."""
    from ..formats import csv_text

    return hashlib.sha256(csv_text(instance.with_options(name="field")).encode("utf-8")).hexdigest()
