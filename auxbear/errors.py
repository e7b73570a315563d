"""User-facing errors: one line naming the problem and the fix."""

from __future__ import annotations

import difflib
import typing

from pydantic import BaseModel, ValidationError


class StudyError(Exception):
    """A study (or other input) that cannot be run; the message is one line, fit to print."""


def _model_at(model: type, loc: tuple) -> type | None:
    """The pydantic model class reached by following ``loc`` from ``model``, if any."""
    for part in loc:
        if isinstance(part, int) or model is None:
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        model = _unwrap_model(field.annotation)
    return model


def _unwrap_model(annotation) -> type | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _unwrap_model(arg)
        if found is not None:
            return found
    return None


def _model_names(cls=BaseModel) -> set[str]:
    names = set()
    for sub in cls.__subclasses__():
        names |= {sub.__name__} | _model_names(sub)
    return names


def format_loc(loc: tuple, prefix: str = "") -> str:
    tags = _model_names()
    out = prefix
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in tags or "[" in str(part) or str(part).startswith("function-"):
            continue  # pydantic's union and validator tags, meaningless to a user
        else:
            out += f".{part}" if out else str(part)
    return out


def from_validation_error(
    err: ValidationError, model: type, source: str, prefix: str = ""
) -> StudyError:
    """Turn the first error of a pydantic ``ValidationError`` into a one-line ``StudyError``."""
    e = err.errors(include_url=False)[0]
    loc = tuple(e["loc"])
    where = format_loc(loc, prefix) or "study"
    kind = e["type"]
    if kind == "extra_forbidden":
        parent = _model_at(model, loc[:-1])
        allowed = list(parent.model_fields) if parent is not None else []
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.5)
        hint = f"did you mean '{close[0]}'?" if close else f"valid keys: {', '.join(allowed)}"
        msg = f"unknown key; {hint}"
    elif kind == "missing":
        msg = "required field is missing; add it"
    elif kind in ("finite_number",):
        msg = "must be a finite number (NaN and infinity are not allowed)"
    else:
        msg = e["msg"]
        if "input" in e and kind not in ("value_error", "assertion_error"):
            msg += f" (got {e['input']!r})"
        msg = msg.replace("Value error, ", "")
    return StudyError(f"{source}: {where}: {msg}")
