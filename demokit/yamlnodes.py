"""Compose YAML into position-keeping nodes, with bounds, and construct scalars safely.

Scripts and key files are composed (never loaded) with ``yaml.SafeLoader``, so no tag
can run code and every value keeps its line and column. Composing alone still has two
ways to run away: nesting (``[[[[…`` recurses once per level) and aliases (an anchor
used 10,000 times makes every reader walk it 10,000 times). Both are bounded here, and
both errors point at the offending spot. Scalars are built through one function that
turns a bad tagged value (``!!float abc``, ``!!bool maybe``) into a ValueError.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
import yaml.reader
from yaml.composer import Composer, ComposerError
from yaml.constructor import SafeConstructor
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import Resolver
from yaml.scanner import Scanner

from demokit.errors import InputError

#: Deeper than any script needs (a clip's key list is 5 levels down), far below Python's recursion limit.
MAX_DEPTH = 64
#: Values that aliases may add: generous for shared parameter blocks, far below a "billion laughs".
MAX_ALIASED_VALUES = 100_000


class _Bounded(Composer, SafeConstructor, Resolver):
    """SafeLoader's composer, refusing deep nesting and alias expansion beyond the limits above;
    the subclasses below give it its events."""

    def _start(self) -> None:
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._depth = 0
        self._aliased = 0
        self._sizes: dict[int, int] = {}  # id(node) → values it stands for, aliases expanded

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        event = self.peek_event()
        if isinstance(event, AliasEvent):
            node = super().compose_node(parent, index)
            self._aliased += self._sizes.get(id(node), 1)
            if self._aliased > MAX_ALIASED_VALUES:
                raise ComposerError(
                    None,
                    None,
                    f"aliases expand the document to more than {MAX_ALIASED_VALUES} extra values; "
                    "write the values out or share fewer of them",
                    event.start_mark,
                )
            return node
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise ComposerError(None, None, f"nested more than {MAX_DEPTH} levels deep", event.start_mark)
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._sizes[id(node)] = 1 + sum(self._sizes.get(id(child), 1) for child in _children(node))
        return node


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


class _PythonLoader(_Bounded, Reader, Scanner, Parser):
    """PyYAML's own parser: slower, with the clearer messages."""

    def __init__(self, stream: str) -> None:
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)
        self._start()


try:  # libyaml's event parser is ~8x faster than PyYAML's on a long script
    from yaml.cyaml import CParser

    class _FastLoader(_Bounded, CParser):
        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            self._start()

    _LOADERS: tuple[type, ...] = (_FastLoader, _PythonLoader)
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    _LOADERS = (_PythonLoader,)


def _node_tree(text: str, loader_class: type) -> Node | None:
    loader = loader_class(text)
    try:
        return loader.get_single_node()
    finally:
        loader.dispose()


def decode(data: bytes, file: str | Path) -> str:
    """YAML text from a file's bytes: UTF-8, or an InputError at the first byte that is not."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        column = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise InputError(f"not UTF-8 text: byte 0x{data[e.start]:02x} ({e.reason})", file, line, column) from None


def compose(text: str, file: str | Path | None, what: str = "invalid YAML") -> Node | None:
    """The node tree of ``text`` (None when empty); an InputError at the problem's line and column."""
    try:
        try:
            return _node_tree(text, _LOADERS[0])
        except yaml.MarkedYAMLError:
            # Bad YAML: read it again with PyYAML's parser for its message (same position).
            return _node_tree(text, _LOADERS[-1])
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (None, None)
        raise InputError(f"{what}: {e.problem or e.context}", file, line, col) from None
    except yaml.reader.ReaderError as e:  # a character YAML forbids: its position is an offset
        line = text.count("\n", 0, e.position) + 1
        column = e.position - (text.rfind("\n", 0, e.position) + 1) + 1
        code = ord(e.character) if isinstance(e.character, str) else e.character
        raise InputError(f"{what}: character #x{code:04x} ({e.reason})", file, line, column) from None
    except yaml.YAMLError as e:
        raise InputError(f"{what}: {' '.join(str(e).split())}", file) from None


_CONSTRUCTOR = yaml.SafeLoader("")


def scalar(node: ScalarNode) -> Any:
    """The Python value of a scalar node; ValueError when its tag and text disagree."""
    try:
        return _CONSTRUCTOR.construct_object(node)
    except (ValueError, KeyError, OverflowError, TypeError, yaml.YAMLError) as e:
        raise ValueError(f"{node.value[:40]!r} (not a valid !!{node.tag.rsplit(':', 1)[-1]})") from e
