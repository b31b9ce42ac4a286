"""Turn pydantic validation errors into one-line :class:`StudySpecError` messages.

Shared by every TOML spec loader (environments, studies): the message names the file, the
dotted key (``surface[1].normal``, ``method.step_time``), the bad value and what is
allowed, so the CLI can print it on one line and exit 2.
"""

from __future__ import annotations

from collections.abc import Iterable

from pydantic import BaseModel, ValidationError

from pushrec_cosim.errors import StudySpecError


def format_loc(loc: Iterable[object], skip: Iterable[str] = ()) -> str:
    """A pydantic error location as a dotted key: ``("surface", 1, "mu")`` -> ``surface[1].mu``.

    Args:
        loc: the error's ``loc`` tuple.
        skip: location parts that are not user keys (discriminator tags, ``function-after``
            wrappers...) and are left out.
    """
    skip = set(skip)
    parts: list[str] = []
    for x in loc:
        if isinstance(x, int):
            if parts:
                parts[-1] = f"{parts[-1]}[{x}]"
            else:
                parts.append(f"[{x}]")
        elif str(x) in skip or str(x).startswith(("function-", "list[", "tuple[")):
            continue
        else:
            parts.append(str(x))
    return ".".join(parts)


def allowed_keys(model: type[BaseModel], loc: Iterable[object]) -> list[str] | None:
    """The keys a model accepts at the parent of ``loc`` (best effort; ``None`` if unknown)."""
    current: object = model
    for x in list(loc)[:-1]:
        if isinstance(x, int):
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        field = current.model_fields.get(str(x))
        if field is None:
            return None
        current = _model_of(field.annotation)
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return None


def _model_of(annotation: object) -> object:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        m = _model_of(arg)
        if m is not None:
            return m
    return None


def pydantic_error_to_spec_error(exc: ValidationError, *, file: str | None,
                                 model: type[BaseModel] | None = None,
                                 fix: str | None = None, skip: Iterable[str] = (),
                                 prefix: str = "") -> StudySpecError:
    """The first error of ``exc`` as a :class:`StudySpecError` naming file and dotted key.

    Args:
        exc: the pydantic error.
        file: the file that was validated.
        model: the validated model class; used to list the allowed keys of an unknown key.
        fix: the default fix hint (e.g. "see studies/environments/env2.toml").
        skip: location parts that are not user keys (discriminator tags).
        prefix: a dotted prefix for the key (when a sub-table was validated alone).
    """
    err = exc.errors()[0]
    loc = tuple(err["loc"])
    key = format_loc(loc, skip)
    if prefix:
        key = f"{prefix}.{key}" if key else prefix
    msg = err["msg"].removeprefix("Value error, ").removeprefix("Assertion failed, ")
    this_fix = fix
    if err["type"] == "extra_forbidden":
        msg = f"unknown key (got {err.get('input')!r})"
        keys = allowed_keys(model, loc) if model is not None else None
        if keys:
            this_fix = "allowed keys here: " + ", ".join(keys)
    elif err["type"] == "missing":
        msg = "missing key"
    else:
        msg = f"{msg} (got {_short(err.get('input'))})"
    return StudySpecError(msg, file=file, key=key or None, fix=this_fix)


def _short(value: object, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
