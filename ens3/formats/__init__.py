"""Network export and import: ens3 JSON, EvoSun XML (ISEE), NERD .onn, C, Python and drawings.

``export(module, fmt, path, prefix="ens3_net")`` writes one format and returns the files written;
``load_network(path)`` reads any network file ens3 knows (JSON, EvoSun ``<Net>`` or ``<Evolution>``,
NERD ``.onn``), by suffix or, failing that, by content. Formats that drop or let the target tool
ignore part of a network say so with a :class:`LossWarning`. See docs/export.md.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ens3.errors import Ens3Error
from ens3.formats import c_code, drawing, evosun_xml, nerd_onn, python_code
from ens3.formats._xml import FormatError, LossWarning
from ens3.neuromodule import NeuroModule

__all__ = [
    "FORMATS",
    "Format",
    "FormatError",
    "LossWarning",
    "export",
    "format_for_suffix",
    "load_network",
]


@dataclass(frozen=True)
class Format:
    """One export format: its name, the suffixes it is recognised by, and what it writes."""

    name: str
    suffixes: tuple[str, ...]
    summary: str
    write: Callable[[NeuroModule, Path, str], list[Path]]


def _json(module: NeuroModule, path: Path, prefix: str) -> list[Path]:
    module.save(path)
    return [path]


def _drawing(fmt: str) -> Callable[[NeuroModule, Path, str], list[Path]]:
    return lambda module, path, prefix: [drawing.draw(module, path, fmt)]


FORMATS: dict[str, Format] = {
    f.name: f
    for f in (
        Format("json", (".json",), "ens3.neuromodule/1, the canonical network file", _json),
        Format(
            "evosun-xml",
            (".xml",),
            "ISEE's EvoSun <Net> XML (also read by NERD)",
            lambda m, p, prefix: evosun_xml.write(m, p),
        ),
        Format(
            "nerd-onn", (".onn",), "NERD's .onn network XML (NERD XML V1.0)", lambda m, p, prefix: nerd_onn.write(m, p)
        ),
        Format("c", (".c", ".h"), "C99 controller: FILE.c and FILE.h", c_code.write),
        Format("python", (".py",), "dependency-free Python controller module", python_code.write),
        Format(
            "dot", (".dot", ".gv"), "Graphviz DOT text of the drawing", lambda m, p, prefix: drawing.write_dot(m, p)
        ),
        Format("svg", (".svg",), "drawing as SVG (Graphviz if installed, else matplotlib)", _drawing("svg")),
        Format("png", (".png",), "drawing as PNG (Graphviz if installed, else matplotlib)", _drawing("png")),
    )
}


def format_for_suffix(path: str | os.PathLike[str]) -> str | None:
    """The export format a file name implies (``net.onn`` → ``nerd-onn``), or None."""
    suffix = Path(path).suffix.lower()
    for f in FORMATS.values():
        if suffix in f.suffixes:
            return f.name
    return None


def export(module: NeuroModule, fmt: str, path: str | os.PathLike[str], prefix: str = "ens3_net") -> list[Path]:
    """Write ``module`` in format ``fmt`` to ``path``; the files written (the C format writes two).

    ``prefix`` names the C functions, type and macros (``PREFIX_step`` …) and the Python module's
    docstring; other formats ignore it.
    """
    if fmt not in FORMATS:
        raise Ens3Error(f"unknown export format {fmt!r}; use one of {', '.join(FORMATS)}")
    return FORMATS[fmt].write(module, Path(path), prefix)


def load_network(path: str | os.PathLike[str], individual: str = "best") -> NeuroModule:
    """Read a network file: ``.json`` (ens3), ``.xml`` (EvoSun ``<Net>``/``<Evolution>``) or ``.onn`` (NERD).

    Other suffixes are recognised by content. ``individual`` (best, rank:K, id:N) chooses within an
    ISEE ``<Evolution>`` file and must be ``best`` for every other kind.
    """
    path = Path(path)
    kind = _kind(path)
    if kind == "evosun":
        return evosun_xml.load(path, individual)
    if individual != "best":
        raise Ens3Error(f"--individual {individual} needs a checkpoint, a run directory or an ISEE <Evolution> file")
    if kind == "nerd":
        return nerd_onn.load(path)
    return NeuroModule.load(path)


def _kind(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix == ".json":
        return "json"
    if suffix == ".onn":
        return "nerd"
    try:
        with open(path, "rb") as fh:
            head = fh.read(1 << 16)
    except OSError:
        return "evosun" if suffix == ".xml" else "json"  # the reader reports the missing file
    if suffix != ".xml" and not head.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
        return "json"
    return "nerd" if _root_tag(head) == "net" else "evosun"


class _Found(Exception):
    pass


def _root_tag(head: bytes) -> str | None:
    """The name of the first element, read no further than needed (the reader reports any problem)."""
    from xml.parsers import expat

    parser = expat.ParserCreate()

    def start(tag: str, attrib: dict[str, str]) -> None:
        raise _Found(tag)

    parser.StartElementHandler = start
    parser.EntityDeclHandler = lambda *args: None
    try:
        parser.Parse(head, False)
    except _Found as found:
        return str(found)
    except (expat.ExpatError, LookupError, ValueError):
        return None
    return None
