"""Reading YAML: syntax errors with line numbers, duplicate keys refused, and documents
bounded before they are built.

A YAML alias is a reference, so a 20-line file of nine-fold aliases nested nine deep
expands to 4 x 10^8 values; PyYAML would build them all (minutes, gigabytes). Here the
document is first read as events (nesting depth, counted without recursion), then composed
into its node graph (aliases shared, so cheap), and its expanded size is counted over that
graph with each shared node counted once per use, before a single value is constructed.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from auxbear.errors import StudyError
from auxbear.paths import read_text

MAX_NODES = 2_000_000  # values after alias expansion: a 10^6-value sweep list fits twice
MAX_DEPTH = 64  # nested mappings and lists; the deepest valid study nests about 8
MAX_BYTES = 64 * 2**20  # a study, system or samples file larger than this is not a study


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a mapping with the same key twice (PyYAML keeps the last)."""


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            repeated = key in seen
            seen.add(key)
        except TypeError:  # an unhashable key (a list or a mapping): SafeLoader says so
            break
        if repeated:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _check_depth(text: str, source: str) -> None:
    depth = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise StudyError(
                    f"{source}: YAML nested more than {MAX_DEPTH} levels deep (line "
                    f"{event.start_mark.line + 1}); a study nests a few levels"
                )
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1


def expanded_size(root) -> int:
    """Nodes of the composed graph ``root`` once every alias is expanded, each shared node
    counted once per use (memoised by identity, so the count costs the graph, not the
    expansion)."""
    sizes: dict[int, int] = {}

    def size(node) -> int:
        known = sizes.get(id(node))
        if known is not None:
            return known
        sizes[id(node)] = 1  # a recursive alias (&a [*a]) counts as one value while seen
        if isinstance(node, yaml.SequenceNode):
            total = 1 + sum(size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total = 1 + sum(size(k) + size(v) for k, v in node.value)
        else:
            total = 1
        sizes[id(node)] = total
        return total

    return size(root)


def _compose_bounded(loader, source: str):
    node = loader.get_single_node()
    if node is not None:
        count = expanded_size(node)
        if count > MAX_NODES:
            raise StudyError(
                f"{source}: YAML expands to {count:.3g} values through its aliases (&/*), "
                f"more than {MAX_NODES:,}; write the values out, or use a sweep range "
                "{start, stop, num}"
            )
    return node


def parse_yaml(text: str, source: str):
    """The document ``text`` as Python values, or a one-line ``StudyError``."""
    if len(text) > MAX_BYTES:
        raise StudyError(f"{source}: {len(text) / 2**20:.0f} MiB is too large for a study "
                         f"file (at most {MAX_BYTES // 2**20} MiB)")  # fmt: skip
    try:
        _check_depth(text, source)
        loader = _UniqueKeyLoader(text)
        try:
            node = _compose_bounded(loader, source)
            return None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown place"
        problem = " ".join((e.problem or e.context or "invalid YAML").split())
        raise StudyError(f"{source}: YAML syntax error at {where}: {problem}") from None
    except yaml.YAMLError as e:  # e.g. a character YAML does not accept
        raise StudyError(f"{source}: YAML error: {' '.join(str(e).split())}") from None
    except RecursionError:
        raise StudyError(f"{source}: YAML nested too deeply to read") from None


def read_yaml(path: str | Path):
    """The text of the YAML file ``path`` and its document, each problem one line."""
    text = read_text(path, "study file", max_bytes=MAX_BYTES)
    return text, parse_yaml(text, str(path))
