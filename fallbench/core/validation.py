"""Pydantic validation errors as one ``FILE: FIELD: problem`` line each."""

from __future__ import annotations

import re
from typing import Any

from pydantic import BaseModel, ValidationError

from fallbench.errors import InputError


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("str", "ControllerSpec") or "[" in part or part.startswith(
                ("constrained", "function-")):
            continue  # union branch names ("str", "list[constrained-float]") add nothing
        else:
            out += f".{part}" if out else str(part)
    return out or "-"


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


#: Numbers YAML 1.1 reads as text: an exponent without a sign or without a point (1e9).
_YAML_TEXT_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE]\d+$")


def format_validation_error(source: str, exc: ValidationError, prefix: str = "") -> InputError:
    lines = []
    errors = exc.errors()
    fields = [_loc(tuple(e["loc"])) for e in errors]
    for err, field_name in zip(errors, fields):
        if err["type"] == "string_type" and isinstance(err.get("input"), dict):
            continue  # a mapping was meant as the model branch of a `str | Model` union
        others = [e for e, f in zip(errors, fields) if e is not err and (
            f == field_name or f.startswith(field_name + "[") or f.startswith(field_name + "."))]
        if err["type"].endswith("_type") and any(not e["type"].endswith("_type")
                                                 for e in others):
            continue  # the wrong-type report of the union branch the input was not meant for
        unset = err["type"] == "value_error" and (
            err.get("input") is None or isinstance(err.get("input"), BaseModel))
        if unset and any(e["type"] == "extra_forbidden" and e["loc"][:-1] == err["loc"][:-1]
                         for e in errors):
            continue  # an unset key beside a misspelt one: the unknown key says it all
        loc = _loc(tuple(err["loc"]))
        field = f"{prefix}.{loc}" if prefix and loc != "-" else (prefix or loc)
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; `fallbench schema` lists the keys)"
        elif err["type"] == "string_pattern_mismatch":
            msg = ("must be a name of letters, digits, '_', '-' and '.' (not '.' or '..')"
                   f" (got {_shown(err.get('input'))})")
        elif "input" in err and err["type"] not in ("missing",) and not unset:
            msg = f"{msg} (got {_shown(err['input'])})"
            if isinstance(err["input"], str) and _YAML_TEXT_NUMBER.match(err["input"]):
                msg += "; YAML reads an exponent without its sign as text: write 1.0e+9"
        lines.append(f"{source}: {field}: {msg}")
    # One line per field: a union of str|model reports each branch; keep the first.
    seen, unique = set(), []
    for line in lines:
        key = line.split(": ")[1]
        if key not in seen:
            seen.add(key)
            unique.append(line)
    return InputError(*unique)
