"""Pydantic validation errors as one ``FILE: FIELD: problem`` line each."""

from __future__ import annotations

import difflib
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


def _yaml_number(text: str) -> str:
    """``text`` (a number YAML 1.1 reads as text, e.g. ``1e7``) written so that it reads
    as a number: a point in the mantissa and a signed exponent (``1.0e+7``)."""
    mantissa, exponent = re.split(r"[eE]", text)
    if "." not in mantissa:
        mantissa += ".0"
    elif mantissa.endswith("."):
        mantissa += "0"
    return f"{mantissa}e+{exponent}"


#: Where the keys of a scenario are listed (the default ``keys`` of the message).
SCENARIO_KEYS = "`fallbench schema` lists the keys"


def _misspelt(errors: list[dict]) -> dict[int, str]:
    """Unknown keys that are a misspelling of a required key missing beside them:
    error index of the unknown key -> the required key's name (the missing error is
    then not reported on its own)."""
    out = {}
    for i, err in enumerate(errors):
        if err["type"] != "extra_forbidden" or not err["loc"]:
            continue
        parent, key = tuple(err["loc"][:-1]), str(err["loc"][-1])
        missing = [str(e["loc"][-1]) for e in errors
                   if e["type"] == "missing" and tuple(e["loc"][:-1]) == parent]
        close = difflib.get_close_matches(key, missing, n=1, cutoff=0.6)
        if close:
            out[i] = close[0]
    return out


#: The name patterns of the schemas, in words (any other pattern is quoted as it is).
NAME_PATTERNS = {
    r"^(?!\.{1,2}$)[A-Za-z0-9_.-]+$":
        "a name of letters, digits, '_', '-' and '.' (not '.' or '..')",
    r"^(?:(?!\.{1,2}$)[A-Za-z0-9_.-]+|[^\x00-\x1f]+\.ya?ml)$":
        "a name of letters, digits, '_', '-' and '.', or a .yaml file",
    r"^[A-Za-z0-9_]+$": "a name of letters, digits and '_'",
}


def format_validation_error(source: str, exc: ValidationError, prefix: str = "",
                            keys: str = SCENARIO_KEYS) -> InputError:
    """One line per field; ``keys`` says where the valid keys are listed (an unknown
    key's message)."""
    lines = []
    errors = exc.errors()
    fields = [_loc(tuple(e["loc"])) for e in errors]
    misspelt = _misspelt(errors)
    meant = {(tuple(errors[i]["loc"][:-1]), name) for i, name in misspelt.items()}
    for index, (err, field_name) in enumerate(zip(errors, fields)):
        if err["type"] == "missing" and (tuple(err["loc"][:-1]), str(err["loc"][-1])) in meant:
            continue  # reported as the misspelt key's fix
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
        if err["type"] == "value_error":  # our validators' own sentence
            msg = msg.removeprefix("Value error, ")
        if err["type"] == "extra_forbidden" and index in misspelt:
            msg = f"unknown key; did you mean '{misspelt[index]}' (required)?"
        elif err["type"] == "extra_forbidden":
            msg = f"unknown key (check the spelling; {keys})"
        elif err["type"] == "string_pattern_mismatch" and (
                err.get("ctx", {}).get("pattern") in NAME_PATTERNS):
            msg = (f"must be {NAME_PATTERNS[err['ctx']['pattern']]} "
                   f"(got {_shown(err.get('input'))})")
        elif err["type"] == "string_pattern_mismatch":
            msg = (f"must match {err.get('ctx', {}).get('pattern')} (see its description: "
                   f"{keys}) (got {_shown(err.get('input'))})")
        elif "input" in err and err["type"] not in ("missing",) and not unset and not (
                err["type"] == "value_error" and isinstance(err["input"], dict | list)):
            msg = f"{msg} (got {_shown(err['input'])})"
            if isinstance(err["input"], str) and _YAML_TEXT_NUMBER.match(err["input"]):
                msg += ("; YAML reads an exponent without its sign as text: write "
                        f"{_yaml_number(err['input'])}")
        lines.append(f"{source}: {field}: {msg}")
    # One line per field: a union of str|model reports each branch; keep the first.
    seen, unique = set(), []
    for line in lines:
        key = line.split(": ")[1]
        if key not in seen:
            seen.add(key)
            unique.append(line)
    return InputError(*unique)
