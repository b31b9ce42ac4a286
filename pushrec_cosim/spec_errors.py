"""Turn pydantic validation errors into one-line :class:`StudySpecError` messages.

Shared by every TOML spec loader (environments, studies): the message names the file, the
dotted key (``surface[1].normal``, ``method.step_time``), the bad value and what is
allowed, so the CLI can print it on one line and exit 2.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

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


#: The UTF-8 byte order mark some editors put at the start of a file.
UTF8_BOM = b"\xef\xbb\xbf"


def path_is(path: Path, kind: str = "exists") -> bool:
    """``path.exists()`` / ``is_file()`` / ``is_dir()``, False where the OS refuses the name."""
    try:
        return bool(getattr(path, kind)())
    except OSError:  # a name too long, ...
        return False


def read_toml(path: str | Path, what: str) -> dict:
    """The TOML mapping of ``path`` (a study or environment file); one-line errors.

    A UTF-8 byte order mark is skipped. A missing file, a folder, an unreadable file, a
    file that is not UTF-8 text or not valid TOML raise :class:`StudySpecError` naming
    ``what`` (``"study file"``) and the file.
    """
    import tomllib

    p = Path(path)
    if path_is(p, "is_dir"):
        raise StudySpecError(f"is a folder, not a {what}", file=str(p),
                             fix=f"give the path of a {what} (.toml)")
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise StudySpecError(f"{what} not found", file=str(p),
                             fix=f"give the path of a {what} (.toml)") from None
    except OSError as exc:
        raise StudySpecError(f"cannot read the {what}: {exc.strerror or exc}", file=str(p),
                             fix="check the path and its permissions") from None
    try:
        text = raw.removeprefix(UTF8_BOM).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StudySpecError(f"not a UTF-8 text file (byte {exc.start})", file=str(p),
                             fix="save it as UTF-8 text") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudySpecError(f"not valid TOML: {exc}", file=str(p),
                             fix="see https://toml.io for the syntax") from None
    except RecursionError:  # deeply nested arrays
        raise StudySpecError("not valid TOML: nested too deeply", file=str(p)) from None
