"""ENS³ evolution parameters: one validated, frozen :class:`Params`, its TOML file, ``--set``.

Every parameter is declared once, as a field of :class:`Params` whose ``metadata`` holds its
meaning, its SPEC/ISEE name and its allowed range. Validation, the error messages, the comments of
a written ``params.toml`` and the table in ``docs/parameters.md`` (:func:`markdown_table`) are all
derived from that one declaration. Defaults are SPEC §3's: ISEE's shipped ``khepParam.xml``, but N = 50 as ISEE's
``Population`` constructor has it (the file says 35), and decay variation (0 in the file) 0.1 / 0.1 so that
``decay = true`` does something.

A parameter file is a flat TOML table::

    population = 50
    selection_pressure = 0.55
    selection = "poisson"

Keys left out take their value from a base (the defaults unless told otherwise); unknown keys,
wrong types and out-of-range values are refused with :class:`~ens3.errors.ParameterError`, which
names the source (file, ``--set`` item), the key, what was wrong and what is allowed.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import textwrap
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from ens3.errors import ParameterError
from ens3.files import replacing

__all__ = [
    "FIELDS",
    "NAMES",
    "ParamField",
    "Params",
    "changes",
    "load_params",
    "markdown_table",
    "parse_set",
    "render_params",
    "write_params",
]


def _p(
    default: Any,
    doc: str,
    symbol: str,
    *,
    min: float | None = None,
    max: float | None = None,
    min_open: bool = False,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """Declare one parameter: default, meaning, SPEC/ISEE name and allowed range."""
    return dataclasses.field(
        default=default,
        metadata={
            "doc": doc,
            "symbol": symbol,
            "min": min,
            "max": max,
            "min_open": min_open,
            "choices": choices,
        },
    )


@dataclass(frozen=True)
class Params:
    """The parameters of one ENS³ run (SPEC §3); every instance is valid.

    Construct with keywords (``Params(population=100)``), :meth:`from_dict`, :func:`load_params`
    or :func:`parse_set`; derive changed copies with :meth:`replace`. Values are normalised on
    construction: an ``int`` given for a float parameter becomes a ``float``, an integral ``float``
    given for an integer parameter becomes an ``int``.
    """

    # --- population and selection (S) ---
    population: int = _p(
        50,
        "Target population size. The actual size fluctuates around it, since every individual's "
        "offspring count is drawn from a Poisson distribution. At most 10000: the population is kept in memory "
        "with room for max_hidden neurons in every network.",
        "N",
        min=1,
        max=10_000,
    )
    selection_pressure: float = _p(
        0.55,
        "Selection pressure in λ_i = N·exp(−γ(P_max − P_i)/σ) / Σ_j exp(−γ(P_max − P_j)/σ). "
        "0 gives every individual the same expected offspring N/n; larger is greedier.",
        "γ",
        min=0,
    )
    selection: str = _p(
        "poisson",
        "'poisson': the ISEE formula on system fitness; 'rank': the same formula on ranks "
        "(P_i → −rank_i, σ → the standard deviation of the ranks), invariant to fitness scale.",
        "S (ranking + Poisson; rank mode: SPEC extension)",
        choices=("poisson", "rank"),
    )
    keep_best: int = _p(
        1,
        "Elitism: the keep_best best individuals by system fitness get at least one offspring.",
        "keep_best",
        min=0,
    )
    # --- structural variation (V) ---
    p_insert_neuron: float = _p(
        0.1,
        "Per existing neuron, the probability of inserting a hidden neuron (bias 0) while the "
        "network has fewer than max_hidden.",
        "p_in",
        min=0,
        max=1,
    )
    p_delete_neuron: float = _p(
        0.1,
        "Per non-fixed hidden neuron, the probability of deleting it.",
        "p_dn",
        min=0,
        max=1,
    )
    p_insert_synapse: float = _p(
        0.1,
        "Per ordered pair (source, target) without a synapse, target not an input, neither end "
        "fixed: the probability of adding one, weight ~ N(0, σ_w). Self-connections allowed.",
        "p_is",
        min=0,
        max=1,
    )
    p_delete_synapse: float = _p(
        0.1,
        "Per non-fixed synapse, the probability of deleting it.",
        "p_ds",
        min=0,
        max=1,
    )
    connectivity: float = _p(
        0.5,
        "For a newly inserted neuron: the probability of each of its synapses (from each "
        "existing neuron, to each non-input neuron), weights ~ N(0, σ_w).",
        "connectivity",
        min=0,
        max=1,
    )
    max_hidden: int = _p(
        5,
        "The largest number of hidden neurons a network may have (neuron insertion stops there). At most 100: "
        "ENS³ evolves small networks, and every individual keeps room for this many.",
        "max_hidden",
        min=0,
        max=100,
    )
    symmetric: bool = _p(
        False,
        "Keep every network left–right symmetric (SPEC extension, after NERD's symmetry constraint): input i "
        "mirrors input k+1−i, output j output m+1−j, hidden neurons named for their side pair up (H1R–H1L, "
        "O1R–O1L, the book's names) and the others in order, H1–H2, H3–H4 …; after V each neuron and synapse "
        "of the first side (the lower slot) is copied onto its mirror image. For sensors and motors numbered from one "
        "side of the machine to the other.",
        "symmetric",
    )
    # --- weight and bias variation (V) ---
    p_weight: float = _p(
        0.3,
        "Per non-fixed synapse, the probability of a weight change δ ~ N(0, σ_w).",
        "p_w",
        min=0,
        max=1,
    )
    sigma_weight: float = _p(
        1.0,
        "Standard deviation of weight changes and of the weights of new synapses.",
        "σ_w",
        min=0,
    )
    limit_weight: float = _p(
        20.0,
        "Weights stay within ±limit_weight: a change that would reach it moves the weight toward zero by |δ| instead.",
        "limit_w",
        min=0,
        min_open=True,
    )
    p_bias: float = _p(
        0.2,
        "Per non-input, non-fixed neuron, the probability of a bias change δ ~ N(0, σ_b).",
        "p_b",
        min=0,
        max=1,
    )
    sigma_bias: float = _p(
        0.5,
        "Standard deviation of bias changes.",
        "σ_b",
        min=0,
    )
    limit_bias: float = _p(
        10.0,
        "Biases stay within ±limit_bias (a change that would reach it moves the bias toward zero by |δ| instead).",
        "limit_b",
        min=0,
        min_open=True,
    )
    # --- decay variation (V) ---
    decay: bool = _p(
        False,
        "Decay mutation on or off (ISEE's decay change; SPEC §3: decay off). When off, decays are never changed.",
        "decay",
    )
    p_decay: float = _p(
        0.1,
        "When decay is on: per non-input, non-fixed neuron, the probability of a decay change "
        "δ ~ N(0, σ_κ); decays stay in [0, 1].",
        "p_κ",
        min=0,
        max=1,
    )
    sigma_decay: float = _p(
        0.1,
        "Standard deviation of decay changes.",
        "σ_κ",
        min=0,
    )
    # --- evaluation (E) ---
    cost_neuron: float = _p(
        0.0,
        "Cost per hidden neuron: system fitness = raw fitness − c_n·(hidden neurons) − "
        "c_s·(synapses). Keeps networks small.",
        "c_n",
        min=0,
    )
    cost_synapse: float = _p(
        0.0,
        "Cost per synapse (see cost_neuron).",
        "c_s",
        min=0,
    )
    evaluation_steps: int = _p(
        0,
        "How many samples/steps each evaluation runs; 0 = the task's default.",
        "evaluation steps (EvoSun)",
        min=0,
    )

    def __post_init__(self) -> None:
        values, errors = {}, []
        for f in FIELDS:
            value, error = f.check(getattr(self, f.name))
            if error:
                errors.append(error)
            values[f.name] = value
        if errors:
            raise ParameterError("Params: " + "; ".join(errors))
        for name, value in values.items():  # normalise int ↔ float
            object.__setattr__(self, name, value)

    @classmethod
    def from_dict(
        cls,
        d: Mapping[str, Any],
        *,
        source: str = "parameters",
        base: Params | None = None,
    ) -> Params:
        """Build from a mapping of parameter keys; keys left out come from ``base`` (defaults).

        Every problem (unknown key — with a "did you mean …?" suggestion —, wrong type, out of
        range) is collected into one :class:`ParameterError` prefixed with ``source``.
        """
        if not isinstance(d, Mapping):
            raise ParameterError(f"{source}: expected a table of parameter keys, got {_describe(d)}")
        # each field's own type, checked by its Field
        values: dict[str, Any] = (base if base is not None else _DEFAULTS).to_dict()
        errors = []
        for key, raw in d.items():
            f = _BY_NAME.get(key) if isinstance(key, str) else None
            if f is None:
                errors.append(_unknown(key, raw))
                continue
            value, error = f.check(raw)
            if error:
                errors.append(error)
            values[key] = value
        if errors:
            raise ParameterError(f"{source}: " + "; ".join(errors))
        return cls(**values)

    def to_dict(self) -> dict[str, int | float | str | bool]:
        """The parameters as plain scalars, in field order."""
        return {f.name: getattr(self, f.name) for f in FIELDS}

    def replace(self, **updates: Any) -> Params:
        """A copy with ``updates`` applied, validated like :meth:`from_dict`."""
        return Params.from_dict(updates, source="Params.replace", base=self)


@dataclass(frozen=True)
class ParamField:
    """One parameter as the docs, the file comments and the validator see it."""

    name: str
    type: type  # int, float, str or bool
    default: Any
    doc: str
    symbol: str
    min: float | None
    max: float | None
    min_open: bool
    choices: tuple[str, ...] | None

    @property
    def range(self) -> str:
        """The allowed values, briefly: ``[0, 1]``, ``integer ≥ 1``, ``> 0``, ``poisson | rank``."""
        if self.type is bool:
            return "true | false"
        if self.choices:
            return " | ".join(self.choices)
        kind = "integer " if self.type is int else ""
        lo = None if self.min is None else _num(self.min)
        hi = None if self.max is None else _num(self.max)
        if lo is not None and hi is not None:
            interval = f"{'(' if self.min_open else '['}{lo}, {hi}]"
            return f"{kind}in {interval}" if kind else interval
        if lo is not None:
            return f"{kind}{'>' if self.min_open else '≥'} {lo}"
        return kind.strip() or "any number"

    @property
    def allowed(self) -> str:
        """The allowed values as a phrase for error messages."""
        if self.type is bool:
            return "true or false"
        if self.choices:
            return "one of " + ", ".join(f"'{c}'" for c in self.choices)
        if self.type is int:
            return "an " + self.range
        rng = self.range
        return f"a number in {rng}" if rng.startswith(("[", "(")) else f"a number {rng}"

    def check(self, value: Any) -> tuple[Any, str | None]:
        """Return ``(normalised value, None)`` or ``(value, "key must be …, got …")``."""
        if self._valid(value):
            if self.type is int:
                return int(value), None
            if self.type is float:
                return float(value), None
            return value, None
        return value, f"{self.name} must be {self.allowed}, got {_describe(value)}"

    def _valid(self, value: Any) -> bool:
        if self.type is bool:
            return isinstance(value, bool)
        if self.type is str:
            return isinstance(value, str) and value in (self.choices or ())
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        if isinstance(value, float) and not math.isfinite(value):
            return False
        if self.type is int and isinstance(value, float) and not value.is_integer():
            return False
        if self.min is not None and (value <= self.min if self.min_open else value < self.min):
            return False
        return self.max is None or value <= self.max


FIELDS: tuple[ParamField, ...] = tuple(
    ParamField(
        name=f.name,
        type=type(f.default),
        default=f.default,
        doc=f.metadata["doc"],
        symbol=f.metadata["symbol"],
        min=f.metadata["min"],
        max=f.metadata["max"],
        min_open=f.metadata["min_open"],
        choices=f.metadata["choices"],
    )
    for f in dataclasses.fields(Params)
)
"""Every parameter, in field order (the order of files, docs and :func:`changes`)."""

NAMES: tuple[str, ...] = tuple(f.name for f in FIELDS)
_BY_NAME = {f.name: f for f in FIELDS}


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"{'true' if value else 'false'} (a boolean)"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, int):
        return f"{value} (an integer)"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    return f"{value!r} (a {type(value).__name__})"


def _unknown(key: Any, value: Any) -> str:
    if isinstance(value, Mapping):
        what = f"unknown table [{key}] (parameters are flat key = value lines, no tables)"
    else:
        what = f"unknown parameter {str(key)!r}"
    close = difflib.get_close_matches(str(key), NAMES, n=1, cutoff=0.6)
    if close:
        return f"{what} (did you mean {close[0]!r}?)"
    return f"{what} (known: {', '.join(NAMES)})"


_DEFAULTS = Params()


# --- files ---


def load_params(path: str | os.PathLike[str], *, base: Params | None = None) -> Params:
    """Read a flat TOML parameter file; keys left out come from ``base`` (the defaults).

    Raises :class:`ParameterError` naming the file for a missing/unreadable file, invalid TOML
    (with tomllib's line and column), unknown keys, wrong types and out-of-range values.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ParameterError(f"{path}: parameter file not found") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read parameter file: {exc.strerror or exc}") from None
    try:
        table = tomllib.loads(data.decode("utf-8-sig"))  # a byte-order mark (some Windows editors) is not TOML
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: invalid TOML: {exc}") from None
    return Params.from_dict(table, source=str(path), base=base)


_HEADER = """\
ENS³ evolution parameters (see docs/parameters.md).

While a run goes on, this file is re-read at every generation boundary: edit a value and save
the file; the change applies from the next generation and is logged in the checkpoint. An
invalid edit (unknown key, wrong type, value out of range, broken TOML) is reported and ignored,
and the previous values stay in force. Keys left out keep their current value. Strings are
quoted ("rank"), booleans are lowercase (true, false). At the start of a run, values can also be
given with --set key=value or in a [params] table of the run configuration.
"""


def render_params(params: Params) -> str:
    """The commented, flat TOML text :func:`write_params` writes."""
    lines = [_comment(_HEADER.rstrip("\n")), ""]
    for f in FIELDS:
        default = tomli_w.dumps({"v": f.default}).strip()[len("v = ") :]
        spec = f" SPEC/ISEE: {f.symbol}." if f.symbol != f.name else ""
        lines.append(_comment(f"{f.doc}{spec} Allowed: {f.range}. ENS³ default: {default}."))
        lines.append(tomli_w.dumps({f.name: getattr(params, f.name)}).rstrip("\n"))
        lines.append("")
    return "\n".join(lines)


def _comment(text: str) -> str:
    out: list[str] = []
    for para in text.split("\n"):
        wrapped = textwrap.wrap(para, width=98, break_on_hyphens=False) or [""]
        out.extend(f"# {w}".rstrip() for w in wrapped)
    return "\n".join(out)


def write_params(params: Params, path: str | os.PathLike[str]) -> None:
    """Write ``params`` as a commented, flat TOML file, atomically (:mod:`ens3.files`), so that a reader
    (the engine re-reading ``params.toml``) sees the old file or the new one, never a part. An existing
    file's permissions are kept.
    """
    path = Path(path)
    text = render_params(params)
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        mode = 0o644
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="\n")
        os.chmod(tmp, mode)


# --- command line and run-time edits ---


def parse_set(items: Sequence[str], params: Params) -> Params:
    """Apply ``--set key=value`` items to ``params`` (later items win).

    The value is read as a TOML value (``0.5``, ``3``, ``true``, ``"rank"``); if it is not valid
    TOML it is taken as a bare string, so ``--set selection=rank`` works without quotes.
    """
    if isinstance(items, str):  # a lone string would be iterated character by character
        items = [items]
    updates: dict[str, Any] = {}
    for item in items:
        source = f"--set {item}"
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key:
            raise ParameterError(f"{source}: expected key=value (e.g. --set population=100)")
        f = _BY_NAME.get(key)
        if f is None:
            raise ParameterError(f"{source}: {_unknown(key, None)}")
        try:
            raw = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            raw = text
        value, error = f.check(raw)
        if error:
            raise ParameterError(f"{source}: {error}")
        updates[key] = value
    return Params.from_dict(updates, source="--set", base=params)


def changes(old: Params, new: Params) -> list[tuple[str, object, object]]:
    """``(key, old value, new value)`` for every parameter that differs, in field order."""
    return [
        (f.name, getattr(old, f.name), getattr(new, f.name))
        for f in FIELDS
        if getattr(old, f.name) != getattr(new, f.name)
    ]


def markdown_table(fields: Iterable[ParamField] = FIELDS) -> str:
    """The parameter table of ``docs/parameters.md`` (a test keeps the two identical)."""
    rows = [
        "| key | default | range | meaning | SPEC/ISEE name |",
        "|---|---|---|---|---|",
    ]
    for f in fields:
        default = tomli_w.dumps({"v": f.default}).strip()[len("v = ") :]
        doc = f.doc.replace("|", "\\|")
        rng = f.range.replace("|", "\\|")
        rows.append(f"| `{f.name}` | `{default}` | {rng} | {doc} | {f.symbol} |")
    return "\n".join(rows)
