"""The one YAML reader of every file dfpipe reads: scenes, study configs, calibration files.

Strict, and bounded in the work a small file can cause:

- the file is at most ``max_bytes`` long and decodes as UTF-8 (the message names the byte offset);
- a key appears at most once in a mapping (YAML 1.2 requires it; PyYAML keeps the last silently);
- every key is a string (an integer key would reach code that expects names);
- at most ``max_aliases`` aliases (``*name``), and the document expanded as code will walk it
  (every alias counted at full size) has at most ``max_nodes`` nodes: the "billion laughs" file
  of 700 bytes that expands to 10^9 nodes is refused before anything walks it;
- only the plain YAML tags (no ``!!python/object``): PyYAML's safe constructor, named in the message.

The parser is libyaml's where PyYAML was built with it (ten times faster than the pure-Python one);
the checks run on the composed node graph, which shares each anchored node, so they cost time
linear in the file, not in its expansion.
"""

from __future__ import annotations

import os
from typing import Any

import yaml

from dfpipe.errors import InputError
from dfpipe.io.bounded_read import read_text_bounded

MAX_BYTES = 4 * 1024 * 1024  # a scene or study config is a few kB; a calibration file a few 10 kB
MAX_ALIASES = 256
MAX_NODES = 1_000_000

_BASE = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_BASE):  # libyaml parser, Python constructor: the checks below apply to both
    pass


def _where(node) -> str:
    mark = getattr(node, "start_mark", None)
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "?"


def _check_graph(root, file: str, max_aliases: int, max_nodes: int) -> None:
    """Duplicate and non-string keys, and the size of the expanded document, from the node graph."""
    expanded: dict[int, int] = {}  # id(node) -> nodes of its expansion
    seen: set[int] = set()
    aliases = 0
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        nid = id(node)
        if done:
            if isinstance(node, yaml.MappingNode):
                size = 1 + sum(expanded[id(k)] + expanded[id(v)] for k, v in node.value)
            elif isinstance(node, yaml.SequenceNode):
                size = 1 + sum(expanded[id(v)] for v in node.value)
            else:
                size = 1
            expanded[nid] = size
            if size > max_nodes:
                raise InputError(f"the document expands to more than {max_nodes:,} nodes through its aliases "
                                 f"(at {_where(node)}); write the values out or use fewer aliases", file=file)
            continue
        if nid in seen:  # a second reference to an anchored node: an alias
            aliases += 1
            if aliases > max_aliases:
                raise InputError(f"more than {max_aliases} YAML aliases (*name), at {_where(node)}", file=file)
            if nid not in expanded:
                raise InputError(f"a YAML alias refers to a node that contains it (at {_where(node)})", file=file)
            continue
        seen.add(nid)
        stack.append((node, True))
        if isinstance(node, yaml.MappingNode):
            keys: set = set()
            for k, v in node.value:
                if k.tag == "tag:yaml.org,2002:merge":
                    raise InputError(f"YAML merge keys (<<) are not supported (at {_where(k)})", file=file)
                if not isinstance(k, yaml.ScalarNode) or k.tag != "tag:yaml.org,2002:str":
                    raise InputError(f"a key that is not a string ({k.value!r} at {_where(k)}): quote it",
                                     file=file)
                if k.value in keys:
                    raise InputError(f"duplicate key '{k.value}' at {_where(k)} (a key may appear once in a "
                                     "mapping)", file=file, key=k.value)
                keys.add(k.value)
                stack.append((v, False))
                stack.append((k, False))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((v, False) for v in reversed(node.value))


def loads(text: str, file: str = "<string>", *, max_aliases: int = MAX_ALIASES, max_nodes: int = MAX_NODES) -> Any:
    """Parse YAML text strictly (see the module docstring); errors name ``file``."""
    loader = _Loader(text)
    try:
        try:
            node = loader.get_single_node()
        except yaml.YAMLError as exc:
            raise InputError(f"not valid YAML ({' '.join(str(exc).split())})", file=file) from None
        if node is None:
            return None
        _check_graph(node, file, max_aliases, max_nodes)
        try:
            return loader.construct_document(node)
        except yaml.constructor.ConstructorError as exc:
            tag = getattr(exc, "problem", "") or str(exc)
            raise InputError(f"YAML tag not allowed ({' '.join(tag.split())}); only plain values, lists and "
                             "mappings", file=file) from None
    finally:
        loader.dispose()


def load(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES, max_aliases: int = MAX_ALIASES,
         max_nodes: int = MAX_NODES) -> Any:
    """Read a YAML file strictly; every error is an :class:`InputError` naming the file."""
    text = read_text_bounded(path, max_bytes, "YAML file")
    return loads(text, str(path), max_aliases=max_aliases, max_nodes=max_nodes)
