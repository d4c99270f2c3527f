"""Certificates: made by the exact solvers, re-checked (or re-proved) by anyone.

:func:`make_certificate` solves an instance under a model with the exact solver and records
the route, its length (exact double and millimetres), corrections, success probability, how it
was proven, the field's digest and the uavplan version. :func:`verify_certificate`
regenerates the field, compares its digest, re-evaluates the certified route (or each route of
a front) and, with ``prove``, solves again and compares the optimum.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import (FORMAT, LENGTH_TOLERANCE, MODELS, PATH_LIMITS, PROBABILITY_TOLERANCE, LibraryInstance, field_digest,
               read_certificate)

__all__ = ["make_certificate", "verify_certificate", "Check"]

PRECISION = ("IEEE double; exact Euclidean (or arc plus tangent) leg lengths, no rounding of distances or "
             "coordinates; lengths match within 1 mm, probabilities within 1e-12")
LIMITED_PRECISION = ("IEEE double; legs flown within the climb and descent limits as docs/model.md states (level "
                     "arc plus tangent, helix turns where a leg is steep), no rounding of distances or coordinates; "
                     "lengths match within 1 mm, probabilities within 1e-12")


def _proof(result) -> dict:
    if result.optimal:
        return {"status": "optimal", "method": "exact (label setting; turn-aware branch and bound; exact front)"}
    return {"status": "bound", "lower_bound_m": result.lower_bound, "gap": result.gap}


def _entry(instance, result) -> dict:
    return {"route": [int(point) for point in result.route], "length_m": float(result.length),
            "length_mm": int(round(result.length * 1000)), "corrections": int(result.corrections),
            "success_probability": result.success_probability}


def make_certificate(item: LibraryInstance, model: str) -> dict:
    """Solve ``item`` under ``model`` exactly and write down what was proven."""
    from ..solvers import solve
    from ..version import __version__

    objective, radius = MODELS[model]
    instance = item.load(model)
    result = solve("exact", instance, {"objective": objective})
    data = {
        "format": FORMAT, "instance": item.name, "family": item.family,
        "field": {"dataset": item.dataset, "recipe": item.recipe, "points": instance.n,
                  "sha256": field_digest(instance)},
        "model": {"name": model, "objective": objective, "turn_radius_m": radius, "approximate_turns": False,
                  "limits": instance.limits.as_dict(), "p_success": instance.p_success,
                  "fail_residual": instance.fail_residual},
        "proof": _proof(result), "uavplan_version": __version__, "precision": PRECISION,
    }
    if model in PATH_LIMITS:  # keys added with the limited models; the others' certificates stay as they were
        data["model"]["max_climb_deg"], data["model"]["max_descent_deg"] = PATH_LIMITS[model]
        data["precision"] = LIMITED_PRECISION
    if objective == "reliability":
        data["front"] = [_entry(instance, entry) for entry in result.front]
    else:
        data.update(_entry(instance, result))
    return data


@dataclass(frozen=True)
class Check:
    """The outcome of checking one certificate: ``ok``, and the first problem if not."""

    name: str
    model: str
    ok: bool
    detail: str
    seconds: float


def _check_entry(instance, entry: dict, where: str) -> str | None:
    from ..route import evaluate_route

    evaluation = evaluate_route(instance, entry["route"])
    if not evaluation.feasible:
        return f"{where}: the certified route is infeasible ({evaluation.violation})"
    if abs(evaluation.length - entry["length_m"]) > LENGTH_TOLERANCE:
        return f"{where}: the route is {evaluation.length:,.3f} m, the certificate says {entry['length_m']:,.3f} m"
    if evaluation.corrections != entry["corrections"]:
        return f"{where}: {evaluation.corrections} corrections, the certificate says {entry['corrections']}"
    certified = entry.get("success_probability")
    if certified is not None and instance.has_unreliable and abs(
            (evaluation.success_probability or 0.0) - certified) > PROBABILITY_TOLERANCE:
        return f"{where}: success probability {evaluation.success_probability}, the certificate says {certified}"
    return None


def verify_certificate(item: LibraryInstance, model: str, prove: bool = False, folder=None) -> Check:
    """Check the certificate of ``item`` under ``model`` (see the module's notes)."""
    import time

    started = time.perf_counter()

    def outcome(problem: str | None) -> Check:
        held = ("the field regenerates to the certified one; every certified route evaluates to its length and "
                "corrections" + ("; re-solved to the same optimum" if prove else ""))
        return Check(item.name, model, problem is None, problem or held, time.perf_counter() - started)

    data = read_certificate(item.name, model, folder)
    instance = item.load(model)
    digest = field_digest(instance)
    if digest != data["field"]["sha256"]:
        return outcome(f"the regenerated field differs from the certified one (sha256 {digest[:12]} against "
                       f"{data['field']['sha256'][:12]})")
    entries = data.get("front") or [data]
    for number, entry in enumerate(entries, 1):
        problem = _check_entry(instance, entry, f"front point {number}" if "front" in data else "route")
        if problem:
            return outcome(problem)
    if prove:
        fresh = make_certificate(item, model)
        if fresh["proof"]["status"] != "optimal" and data["proof"]["status"] == "optimal":
            return outcome("the exact solver no longer proves this optimum")
        old = [(e["length_m"], e.get("success_probability")) for e in entries]
        new = [(e["length_m"], e.get("success_probability")) for e in (fresh.get("front") or [fresh])]
        if len(old) != len(new) or any(abs(a[0] - b[0]) > LENGTH_TOLERANCE or (
                a[1] is not None and b[1] is not None and abs(a[1] - b[1]) > PROBABILITY_TOLERANCE)
                for a, b in zip(old, new)):
            return outcome(f"re-solved: {', '.join(f'{length:,.3f}' for length, _ in new)} m against the "
                           f"certified {', '.join(f'{length:,.3f}' for length, _ in old)} m")
    return outcome(None)
