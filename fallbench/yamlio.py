"""Strict YAML: the reader of every configuration file (scenarios, robot.yaml).

It refuses what a careless or hostile file could do silently: a key given twice (YAML
keeps the last), an alias that expands past :data:`ALIAS_BUDGET` nodes (a "billion
laughs" bomb), nesting deeper than :data:`MAX_DEPTH`, and any tag beyond plain YAML
(``!!python/...``). Every problem is one ``FILE: FIELD: problem`` line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from fallbench.errors import InputError

ALIAS_BUDGET = 20_000  # YAML nodes a document may expand to, aliases included
MAX_DEPTH = 100  # nesting of mappings and sequences
MAX_BYTES = 10_000_000  # a configuration file larger than this is refused


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys."""


def _mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, yaml.Node] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # an unhashable key: let the base constructor say so
            break
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"key {key!r} given twice (YAML would keep only the last)",
                key_node.start_mark)
        seen[key] = key_node
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def _check_size(node: yaml.Node, where: str) -> None:
    """Refuse alias bombs and deep nesting before the document is built."""
    sizes: dict[int, int] = {}
    stack = [(node, 1, False)]
    while stack:  # post-order without recursion: nodes are shared through aliases
        current, depth, done = stack.pop()
        if depth > MAX_DEPTH:
            raise InputError.at(where, _line(current), f"nested more than {MAX_DEPTH} levels "
                                "deep")
        if id(current) in sizes:
            continue
        children = (current.value if isinstance(current, yaml.SequenceNode) else
                    [x for pair in current.value for x in pair]
                    if isinstance(current, yaml.MappingNode) else [])
        if done or not children:
            sizes[id(current)] = 1 + sum(sizes[id(c)] for c in children)
            if sizes[id(current)] > ALIAS_BUDGET:
                raise InputError.at(where, _line(current), (
                    f"expands to more than {ALIAS_BUDGET} values (YAML aliases); write the "
                    "values out or use fewer aliases"))
            continue
        stack.append((current, depth, True))
        stack += [(c, depth + 1, False) for c in children if id(c) not in sizes]


def _line(node: yaml.Node) -> str:
    mark = node.start_mark
    return f"line {mark.line + 1}, column {mark.column + 1}"


def load_yaml(path: str | Path, what: str = "file") -> Any:
    """The data of a YAML file; one-line :class:`InputError` for every problem."""
    path = Path(path)
    source = str(path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise InputError.at(source, "-", f"larger than {MAX_BYTES // 1_000_000} MB")
        text = path.read_text()
    except FileNotFoundError:
        raise InputError.at(source, "-", "file not found") from None
    except IsADirectoryError:
        raise InputError.at(source, "-", f"a folder, not a {what}") from None
    except UnicodeDecodeError as exc:
        raise InputError.at(source, "-", f"not a UTF-8 text file ({exc.reason})") from None
    except OSError as exc:
        raise InputError.at(source, "-", f"cannot read file ({exc.strerror})") from None
    return parse_yaml(text, source)


def parse_yaml(text: str, source: str) -> Any:
    try:
        loader = _StrictLoader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_size(node, source)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "-"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        kind = "YAML" if isinstance(exc, yaml.constructor.ConstructorError) else \
            "YAML syntax error"
        raise InputError.at(source, where, f"{kind}: {problem}") from None
    except RecursionError:
        raise InputError.at(source, "-", f"nested more than {MAX_DEPTH} levels deep") from None
