"""Checks of a results folder before anything is computed (``--out``), and a rescue folder.

:func:`check_out_dir` refuses, with one line naming the folder and the fix: a path that is a
file (or under a file), a folder that cannot be written, a folder holding another study's
results (or ``pushrec study run`` results given to ``pushrec run``), and a non-empty folder
that is not a results folder. ``force`` takes such a folder over (the runs already there
stay; only the index is rewritten). :func:`rescue_dir` is where a computed result goes
when its folder cannot take it, so that nothing computed is lost.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.spec_errors import path_is

#: ``made_by`` of a folder written by ``pushrec run --out`` (one run) and by
#: ``pushrec study run`` (a study; also what an index without ``made_by`` is taken for).
MADE_BY_RUN = "pushrec run"
MADE_BY_STUDY = "pushrec study run"


def check_out_dir(path: str | Path, *, study: str, made_by: str, force: bool = False,
                  key: str = "--out") -> Path:
    """The results folder ``path`` if ``study`` may write there (module docstring)."""
    p = Path(path)
    where = str(p)
    if path_is(p) and not path_is(p, "is_dir"):
        raise StudySpecError("is a file, not a folder", file=where, key=key,
                             fix="give a folder for the results (it is created if missing)")
    if not path_is(p):
        parent = _existing_parent(p)
        _check_names(p, parent, key)
        if not path_is(parent, "is_dir"):
            raise StudySpecError(f"cannot create the folder: {parent} is a file", file=where,
                                 key=key, fix="give a folder path that is not under a file")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise StudySpecError(f"cannot create the folder: {parent} is not writable",
                                 file=where, key=key, fix="give a folder you can write")
        return p
    if not os.access(p, os.W_OK | os.X_OK):
        raise StudySpecError("the folder is not writable", file=where, key=key,
                             fix="give a folder you can write")
    index = p / "study.json"
    if not path_is(index):
        others = [x.name for x in p.iterdir() if x.name not in (".lock", "runs")]
        if others and not force:
            raise StudySpecError(
                f"the folder is not empty and is not a results folder (it holds "
                f"{_names(others)})", file=where, key=key,
                fix="give an empty or new folder, or add --force to write there anyway")
        return p
    try:
        old = json.loads(index.read_text())
        old_name, old_by = str(old["name"]), str(old.get("made_by", MADE_BY_STUDY))
    except (OSError, ValueError, KeyError, TypeError):
        if force:
            return p
        raise StudySpecError("study.json cannot be read", file=str(index), key=key,
                             fix="give another folder, or add --force to replace its index"
                             ) from None
    if force:
        return p
    if old_name != study:
        raise StudySpecError(
            f"the folder holds the results of study {old_name!r}, not {study!r}",
            file=where, key=key, fix="give another folder, or add --force to take it over "
                                     "(its runs stay, the index is rewritten)")
    if made_by == MADE_BY_RUN and old_by != MADE_BY_RUN:
        raise StudySpecError(
            "the folder holds the results of `pushrec study run`; `pushrec run --out` would "
            "rewrite its index to one run", file=where, key=key,
            fix="give another folder, or add --force")
    return p


def check_out_file(path: str | Path, *, key: str) -> Path:
    """A file path that can be written (a report, a URDF): not a folder, its folder makable."""
    p = Path(path)
    if path_is(p, "is_dir"):
        raise StudySpecError("is a folder, not a file", file=str(p), key=key,
                             fix="give a file name, e.g. reports/paper.html")
    parent = _existing_parent(p.parent) if not path_is(p.parent) else p.parent
    if not path_is(parent, "is_dir"):
        raise StudySpecError(f"cannot write there: {parent} is a file", file=str(p), key=key,
                             fix="give a path that is not under a file")
    if not os.access(parent, os.W_OK | os.X_OK) or (path_is(p) and not os.access(p, os.W_OK)):
        raise StudySpecError(f"cannot write there: {parent} is not writable", file=str(p),
                             key=key, fix="give a path you can write")
    return p


def check_plain_dir(path: str | Path, *, key: str) -> Path:
    """A folder path that can be created or written (``pushrec fmu build --out``)."""
    p = Path(path)
    if path_is(p) and not path_is(p, "is_dir"):
        raise StudySpecError("is a file, not a folder", file=str(p), key=key,
                             fix="give a folder (it is created if missing)")
    parent = p if path_is(p) else _existing_parent(p)
    _check_names(p, parent, key)
    if not path_is(parent, "is_dir"):
        raise StudySpecError(f"cannot create the folder: {parent} is a file", file=str(p),
                             key=key, fix="give a folder path that is not under a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StudySpecError(f"{parent} is not writable", file=str(p), key=key,
                             fix="give a folder you can write")
    return p


def rescue_dir(study: str) -> Path:
    """A folder for results that their own folder could not take (created here)."""
    from pushrec_cosim.config.paths import cache_dir

    p = cache_dir() / "rescued" / study / "runs"
    p.mkdir(parents=True, exist_ok=True)
    return p


def _check_names(p: Path, parent: Path, key: str) -> None:
    """Refuse a path with a name longer than the file system allows (nothing created)."""
    try:
        limit = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    long = [x for x in p.parts if len(os.fsencode(x)) > limit]
    if long:
        raise StudySpecError(f"cannot create the folder: a name is longer than {limit} bytes "
                             f"({long[0][:20]}...)", file=str(p)[:200], key=key,
                             fix="give shorter folder names")


def _existing_parent(p: Path) -> Path:
    q = p.absolute()
    while not path_is(q) and q != q.parent:
        q = q.parent
    return q


def _names(names: list[str], limit: int = 3) -> str:
    shown = ", ".join(sorted(names)[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")
