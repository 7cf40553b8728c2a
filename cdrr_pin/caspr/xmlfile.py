"""A small XML reader for CASPR's model files: elements with their line numbers, the DOCTYPE.

CASPR's files are plain XML with a ``<!DOCTYPE root SYSTEM ".../bodies.dtd">`` line. The
standard library's ElementTree neither reports line numbers nor the DOCTYPE, and both are
needed for errors that point at the element at fault, so this module drives the expat parser
(the one ElementTree uses) directly. Entity declarations are refused: a model file has no use
for them, and refusing them rules out entity-expansion bombs whatever the expat version.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from cdrr_pin.errors import CasprFileError

#: Largest model file read [bytes]: CASPR's largest model (a 26-link upper body) is 90 kB.
MAX_FILE_BYTES = 20_000_000


@dataclass
class Element:
    """One XML element: its tag, attributes, text, children and the line it starts on."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[Element] = field(default_factory=list)
    text: str = ""

    def label(self) -> str:
        """``<tag num="2" name="Forearm"> (line 25)``: how messages name this element."""
        keys = [k for k in ("num", "name", "id", "type") if k in self.attrib]
        attrs = "".join(f' {k}="{self.attrib[k]}"' for k in keys)
        return f"<{self.tag}{attrs}> (line {self.line})"

    def __iter__(self) -> Iterator[Element]:
        return iter(self.children)

    def find(self, tag: str) -> Element | None:
        """The first child with this tag, or None."""
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[Element]:
        """The children with this tag, in document order."""
        return [c for c in self.children if c.tag == tag]


@dataclass(frozen=True)
class XmlDocument:
    """A parsed file: its root element and its DOCTYPE (root name and system id, if any)."""

    path: Path
    root: Element
    doctype_name: str | None
    doctype_system: str | None

    def error(self, element: Element | None, problem: str) -> CasprFileError:
        """The error for ``problem`` at ``element`` (the file and the element named)."""
        return CasprFileError(self.path, None if element is None else element.label(), problem)

    def child(self, element: Element, tag: str) -> Element:
        """The one ``<tag>`` child of ``element``; refuses a missing or repeated one."""
        found = element.findall(tag)
        if not found:
            raise self.error(element, f"missing <{tag}> element")
        if len(found) > 1:
            raise self.error(found[1], f"<{tag}> given {len(found)} times in {element.label()}")
        return found[0]

    def text(self, element: Element, tag: str) -> str:
        """The stripped text of the one ``<tag>`` child of ``element``."""
        node = self.child(element, tag)
        if not node.text.strip():
            raise self.error(node, f"<{tag}> is empty")
        return node.text.strip()

    def number(self, element: Element, tag: str) -> float:
        """The finite number held by the one ``<tag>`` child of ``element``."""
        node = self.child(element, tag)
        return self.numbers(node, node.text, f"<{tag}>", 1)[0]

    def vector(self, element: Element, tag: str, size: int) -> tuple[float, ...]:
        """The ``size`` finite numbers held by the one ``<tag>`` child of ``element``."""
        node = self.child(element, tag)
        return self.numbers(node, node.text, f"<{tag}>", size)

    def numbers(self, element: Element, raw: str, what: str, size: int | None) -> tuple[float, ...]:
        """Parse whitespace-separated finite numbers (``size`` of them, or any number if None)."""
        words = raw.split()
        try:
            values = tuple(float(w) for w in words)
        except ValueError:
            raise self.error(element, f"{what} must hold numbers, got {raw.strip()!r}") from None
        if size is not None and len(values) != size:
            raise self.error(
                element, f"{what} must hold {size} number(s), got {len(values)} ({raw.strip()!r})"
            )
        if not all(math.isfinite(v) for v in values):
            raise self.error(element, f"{what} must be finite, got {raw.strip()!r}")
        return values


def read_xml(path: str | os.PathLike[str], root_tag: str, dtd: str, what: str) -> XmlDocument:
    """Parse a CASPR XML file and check that it is the kind of file expected.

    Args:
        path: The file.
        root_tag: The root element CASPR expects (``bodies_system`` or ``cables``).
        dtd: The DTD file name CASPR's DOCTYPE names (``bodies.dtd`` or ``cables.dtd``).
        what: What the file is, for messages (``"CASPR bodies file"``).

    Raises:
        CasprFileError: The file is missing, unreadable, not well-formed XML, declares
            entities, names another DOCTYPE or DTD, or has another root element.
    """
    p = Path(path)
    if not p.is_file():
        if not p.exists():
            raise CasprFileError(p, None, f"{what} not found (check the path)")
        kind = "a directory" if p.is_dir() else "not a regular file"
        raise CasprFileError(p, None, f"the {what} given is {kind}; give the path of the XML file")
    size = p.stat().st_size
    if size > MAX_FILE_BYTES:
        raise CasprFileError(
            p, None, f"{what} is {size} bytes, more than the {MAX_FILE_BYTES} a model file can be"
        )
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise CasprFileError(p, None, f"cannot read the {what} ({exc.strerror or exc})") from None
    parser = expat.ParserCreate()
    stack: list[Element] = []
    roots: list[Element] = []
    doctype: list[tuple[str, str | None]] = []

    def start(tag: str, attrib: dict[str, str]) -> None:
        node = Element(tag, dict(attrib), parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(node)
        stack.append(node)

    def end(_tag: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        if stack:
            stack[-1].text += data

    def doctype_decl(name: str, system: str | None, _public: object, _internal: int) -> None:
        doctype.append((name, system))

    def entity_decl(name: str, *_args: object) -> None:
        raise CasprFileError(
            p,
            f"<!ENTITY {name}> (line {parser.CurrentLineNumber})",
            "entity declarations are not allowed in a CASPR model file; remove them",
        )

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = doctype_decl
    parser.EntityDeclHandler = entity_decl
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise CasprFileError(
            p,
            None,
            f"not well-formed XML: {expat.errors.messages[exc.code]} at line "
            f"{exc.lineno}, column {exc.offset}",
        ) from None
    root = roots[0]
    name, system = doctype[0] if doctype else (None, None)
    doc = XmlDocument(p, root, name, system)
    if name is not None and name != root_tag:
        raise doc.error(
            None,
            f"DOCTYPE {name!r} is not a {what}'s (CASPR's {what}s declare "
            f'<!DOCTYPE {root_tag} SYSTEM ".../{dtd}">); is this the right file?',
        )
    if system is not None and Path(system.replace("\\", "/")).name != dtd:
        raise doc.error(
            None,
            f"DOCTYPE names the DTD {system!r}, not CASPR's {dtd} (a {what} declares "
            f'<!DOCTYPE {root_tag} SYSTEM ".../{dtd}">); is this the right file?',
        )
    if root.tag != root_tag:
        raise doc.error(root, f"the root element must be <{root_tag}> in a {what}")
    return doc
