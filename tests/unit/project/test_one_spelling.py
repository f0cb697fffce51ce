"""Names have one spelling: ``tire`` (the public effect and parameter names, ``tire_liftoff``,
``tire_front.k_n_per_m``) and ``mps`` for metres per second (``speed_mps``; ``speed_ms`` reads like
milliseconds, ``speed_m_per_s`` is a second spelling of the same unit).

The test reads the code of the Python and Rust sources, not their comments or docstrings (prose
may say "tyre"): Python names, Rust words outside comments and string literals, and the
snake-case words inside string literals (dictionary and JSON keys the code writes, e.g.
``"tire_unloaded_s"``). The recordings' format names two ``where`` values ``front_tyre`` and
``rear_tyre``; they are data of that contract and keep its spelling.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

from reference.paths import ROOT

SOURCES = ("rust", "python", "tests", "benches", "scripts")

#: What a name must not contain, each with the spelling to use instead.
FORBIDDEN = {
    "tyre (write tire)": re.compile(r"tyre", re.I),
    "_ms for m/s (write _mps)": re.compile(r"(^|_)(speed|v)_ms$|_to_ms$|^ms_to_|_per_ms$", re.I),
    "_m_per_s (write _mps)": re.compile(r"_m_per_s$", re.I),
}

#: The recordings format's `where` values (its contract, not this code's names).
FORMAT_VALUES = {"front_tyre", "rear_tyre"}

_WORD = re.compile(r"\w+")
_RUST_STRING = re.compile(r'"(?:\\.|[^"\\])*"')
_RUST_COMMENT = re.compile(r"//.*$")


def _keys_in(literal: str) -> list[str]:
    """The snake-case or CamelCase words of a string literal: keys and names, not prose."""
    return [w for w in _WORD.findall(literal) if "_" in w.strip("_") or re.fullmatch(r"(?:[A-Z][a-z0-9]+){2,}", w)]


def _python_names(text: str) -> list[tuple[int, str]]:
    out = []
    tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
    for i, t in enumerate(tokens):
        if t.type == tokenize.NAME:
            out.append((t.start[0], t.string))
        elif t.type == tokenize.STRING:
            # A docstring (a string standing alone as a statement) is prose.
            before = next((p for p in reversed(tokens[:i]) if p.type not in (tokenize.NL, tokenize.COMMENT)), None)
            alone = before is None or before.type in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT)
            after = tokens[i + 1] if i + 1 < len(tokens) else None
            if alone and (after is None or after.type in (tokenize.NEWLINE, tokenize.ENDMARKER)):
                continue
            out += [(t.start[0], w) for w in _keys_in(t.string)]
    return out


def _rust_names(text: str) -> list[tuple[int, str]]:
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        strings = _RUST_STRING.findall(line)
        code = _RUST_COMMENT.sub("", _RUST_STRING.sub('""', line))
        out += [(n, w) for w in _WORD.findall(code)]
        if not line.lstrip().startswith("//"):
            out += [(n, w) for s in strings for w in _keys_in(s)]
    return out


READERS = {".py": _python_names, ".pyi": _python_names, ".rs": _rust_names}


def _offences(names: list[tuple[str, int, str]]) -> list[str]:
    return [
        f"{rel}:{n}: {name}: {what}"
        for rel, n, name in names
        if name not in FORMAT_VALUES
        for what, pattern in FORBIDDEN.items()
        if pattern.search(name)
    ]


def test_the_readers_find_names_and_skip_prose() -> None:
    python = '"""Each tyre."""\n# the tyre\nd = {"tyre_unloaded_s": 1}\ndef kmh_to_ms(speed_ms):\n    return "a tyre"\n'
    rust = 'let v_ms = 1.0; // tyre\nstruct TyreForces; let e = "the tyre\'s spectral_tyre_forces";\n'
    bad = _offences([("x.py", n, w) for n, w in _python_names(python)] + [("x.rs", n, w) for n, w in _rust_names(rust)])
    found = sorted(b.split(": ")[1] for b in bad)
    assert found == sorted(["tyre_unloaded_s", "kmh_to_ms", "speed_ms", "v_ms", "TyreForces", "spectral_tyre_forces"])
    clean = 'let speed_mps = 1.0; let tau_ms = 2.0; let time_ms = 3; let where = "front_tyre";\n'
    assert _offences([("x.rs", n, w) for n, w in _rust_names(clean)]) == []


def test_names_have_one_spelling() -> None:
    names = []
    for top in SOURCES:
        for path in sorted((ROOT / top).rglob("*")):
            reader = READERS.get(path.suffix)
            if reader is None or "target" in path.relative_to(ROOT).parts or not path.is_file():
                continue
            if path.resolve() == Path(__file__).resolve():
                continue  # its samples of what the test catches
            rel = path.relative_to(ROOT).as_posix()
            names += [(rel, n, w) for n, w in reader(path.read_text(encoding="utf-8"))]
    bad = _offences(names)
    assert not bad, "names with the other spelling (docs/architecture.md, Naming):\n" + "\n".join(bad)
