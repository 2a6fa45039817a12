"""Reading and writing the XML network formats (EvoSun, NERD): a small, safe tree with line numbers.

ElementTree forgets where an element stood, and a user with a broken file wants to hear the line.
This module parses with expat into :class:`Node` objects that remember their line and the comments
directly inside them, refuses entity declarations (the "billion laughs" family) and never fetches
external entities. Every problem is a :class:`FormatError` that names the file, the line and the element.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat
from xml.sax.saxutils import quoteattr

from ens3.errors import NetworkError


class FormatError(NetworkError):
    """A network file in a foreign format (EvoSun XML, NERD .onn) is malformed or holds what ens3 cannot run."""


class LossWarning(UserWarning):
    """An export had to leave out part of the network, or the target tool will ignore part of it."""


@dataclass
class Node:
    """One XML element: tag, attributes, the line it starts on, child elements and child comments."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[Node] = field(default_factory=list)
    comments: list[str] = field(default_factory=list)

    def find_all(self, tag: str) -> list[Node]:
        """The direct children called ``tag``, in file order."""
        return [child for child in self.children if child.tag == tag]

    def find(self, tag: str) -> Node | None:
        """The first direct child called ``tag``."""
        for child in self.children:
            if child.tag == tag:
                return child
        return None

    def iter(self, tag: str) -> list[Node]:
        """Every element called ``tag`` in the subtree (this one included), in document order."""
        found = [self] if self.tag == tag else []
        for child in self.children:
            found += child.iter(tag)
        return found


def read_bytes(path: str | os.PathLike[str], what: str) -> bytes:
    """The file's bytes, or a :class:`FormatError` saying why it cannot be read."""
    path = Path(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise FormatError(f"{path}: no such {what} file") from None
    except OSError as exc:
        raise FormatError(f"{path}: cannot read the {what} file ({exc.strerror or exc})") from None


def parse(data: bytes | str, source: str) -> Node:
    """Parse a whole XML document into :class:`Node` objects; ``source`` starts every error message."""
    parser = expat.ParserCreate()
    stack: list[Node] = []
    roots: list[Node] = []

    def start(tag: str, attrib: dict[str, str]) -> None:
        node = Node(tag, dict(attrib), parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(node)
        stack.append(node)

    def end(tag: str) -> None:
        stack.pop()

    def comment(text: str) -> None:
        if stack:
            stack[-1].comments.append(text)

    def refuse_entity(name: str, *args: object) -> None:
        raise FormatError(
            f"{source}: line {parser.CurrentLineNumber}: the document declares the entity {name!r}; "
            "network files may not declare entities"
        )

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CommentHandler = comment
    parser.EntityDeclHandler = refuse_entity
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise FormatError(
            f"{source}: not well-formed XML (line {exc.lineno}, column {exc.offset + 1}: {expat.ErrorString(exc.code)})"
        ) from None
    except (LookupError, ValueError) as exc:  # an encoding Python does not know
        raise FormatError(f"{source}: cannot decode the XML ({exc})") from None
    if not roots:
        raise FormatError(f"{source}: the file holds no XML element")
    return roots[0]


def where(source: str, node: Node) -> str:
    """``net.xml: line 7: <Synapse>`` — the start of an error message about ``node``."""
    return f"{source}: line {node.line}: <{node.tag}>"


def required(source: str, node: Node, name: str) -> str:
    """The attribute ``name`` of ``node``; refuses its absence."""
    value = node.attrib.get(name)
    if value is None:
        raise FormatError(f"{where(source, node)} has no {name} attribute")
    return value


def number(source: str, node: Node, name: str, default: float | None = None) -> float:
    """A finite float attribute, read as ISEE (Java's ``Double.parseDouble``) reads it: ``1.0E-4``, ``1e-04``,
    `` 1.5 ``, ``1.5d`` and ``0x1p3`` are numbers; Python's own extras (``1_000``, ``inf``) are not."""
    text = node.attrib.get(name)
    if text is None:
        if default is None:
            raise FormatError(f"{where(source, node)} has no {name} attribute")
        return default
    try:
        value = _java_double(text)
    except ValueError:
        raise FormatError(f"{where(source, node)}: {name}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise FormatError(f"{where(source, node)}: {name}={text!r} is not a finite number")
    return value


# Java's grammar for Double.parseDouble (java.lang.Double.valueOf): NaN, Infinity, a decimal or a hexadecimal
# with a binary exponent, each with an optional type suffix f, F, d or D; ASCII digits only
_JAVA_DOUBLE = re.compile(
    r"[+-]?(?:NaN|Infinity|(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[fFdD]?"
    r"|0[xX](?:[0-9a-fA-F]+\.?|[0-9a-fA-F]*\.[0-9a-fA-F]+)[pP][+-]?[0-9]+[fFdD]?)\Z"
)
_JAVA_BLANK = "".join(map(chr, range(0x21)))  # what Java's String.trim() removes


def _java_double(text: str) -> float:
    """``text`` as Java's ``Double.parseDouble`` reads it; a ValueError where Java throws."""
    text = text.strip(_JAVA_BLANK)
    if not _JAVA_DOUBLE.match(text):
        raise ValueError(text)
    body = text[:-1] if text[-1] in "fFdD" else text
    if "x" not in body.lower():
        return float(body)
    try:
        return float.fromhex(body)
    except OverflowError:  # Java gives ±Infinity, which number() refuses anyway
        return math.inf


_INTEGER = re.compile(r"\s*\+?\d+\s*\Z")


def integer(source: str, node: Node, name: str) -> int:
    """A non-negative integer attribute."""
    text = required(source, node, name)
    if not _INTEGER.match(text):
        raise FormatError(f"{where(source, node)}: {name}={text!r} is not a non-negative integer")
    return int(text)


def fmt_float(value: float) -> str:
    """The shortest text that reads back as exactly ``value`` (Java's parseDouble and C's strtod alike)."""
    return repr(float(value))


def attr(name: str, value: object) -> str:
    """`` name="value"`` with the value escaped for an attribute."""
    return f" {name}={quoteattr(str(value))}"


_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def xml_text(text: str, what: str) -> str:
    """``text`` if XML 1.0 can hold it; else a :class:`FormatError` naming ``what`` and the character."""
    bad = _NOT_XML.search(text)
    if bad:
        raise FormatError(
            f"{what} {text!r} holds the character {bad.group()!r}, which XML cannot hold; rename it first"
        )
    return text


def comment_text(text: str) -> str:
    """Text made safe inside ``<!-- … -->`` (no ``--``, no trailing ``-``)."""
    text = text.replace("--", "-\\u002d")  # only ever applied to JSON, where \u002d reads back as '-'
    return text + " " if text.endswith("-") else text
