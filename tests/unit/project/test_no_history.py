"""Code comments say what the code does and why, not its history.

Measurements with their dates go to ``benches/history.csv`` and docs/performance.md, the reasons
for a choice to docs/; issue numbers and branch names belong in commit messages. This test reads
every comment and docstring of the Python, Rust and shell sources (not string data, which may hold
dates as test input) and the reasons ``Rules.describe()`` shows to users, and
fails on issue or branch names, dates and measured speed-ups told as a story.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
import warnings

import pytest

from reference.paths import ROOT

SOURCES = ("rust", "python", "tests", "benches", "scripts")

#: What a comment must not say, each with what to write instead.
FORBIDDEN = {
    "an issue number": re.compile(r"\bissues?[ -]#?[0-9]+|\bissue #[0-9]+", re.I),
    "a branch or session name": re.compile(
        r"\b(session|branch|helper|stop) h[0-9]+[a-z]?\b|\(h[0-9]{2}[a-z]?[,;)]|\bh[0-9]{2}[a-z]?'s\b", re.I
    ),
    "a date": re.compile(r"\b20[0-9]{2}-[01][0-9]-[0-3][0-9]\b"),
    "a measured speed-up": re.compile(
        r"\bmeasured\s+[~0-9+-]|[0-9.]+\s*(%|x|×)\s+(faster|slower)|[+-][0-9.]+\s*%\s+(runs|on|in)\b|\bruns/s\b|(faster|slower)\s+by\s+[0-9]",
        re.I,
    ),
    "the work's history": re.compile(
        r"\b(this|the previous|the last|an earlier) (stop|slice|session)\b|\bstop's\b|\bfirst "
        r"slice\b|\bmoonshot\b|\bthe issue (measured|warns|asks)\b",
        re.I,
    ),
}

#: Comments that may keep a match, as (path, a snippet of the line). Keep it short. These lines are
#: in files another change is rewriting at the same time (the Monte-Carlo core and its binding, the
#: comfort command); delete each entry once its line is gone (the test warns about stale ones).
ALLOWED: set[tuple[str, str]] = set()


def _python_comments(text: str) -> list[tuple[int, str]]:
    out = [
        (t.start[0], t.string)
        for t in tokenize.generate_tokens(io.StringIO(text).readline)
        if t.type == tokenize.COMMENT
    ]
    for node in ast.walk(ast.parse(text)):
        # Docstrings: a string standing alone as a statement (module, class, function, attribute).
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            out += [(node.lineno + i, line) for i, line in enumerate(node.value.value.splitlines())]
    return out


def _rust_comments(text: str) -> list[tuple[int, str]]:
    # The part of a line from its first `//` not inside a URL; Rust string literals with `//` are rare here.
    return [
        (n, m.group(0)) for n, line in enumerate(text.splitlines(), 1) if (m := re.search(r"(?<![:\"])//.*$", line))
    ]


def _shell_comments(text: str) -> list[tuple[int, str]]:
    return [(n, m.group(0)) for n, line in enumerate(text.splitlines(), 1) if (m := re.search(r"(^|\s)#.*$", line))]


READERS = {".py": _python_comments, ".pyi": _python_comments, ".rs": _rust_comments, ".sh": _shell_comments}


def _comments() -> list[tuple[str, int, str]]:
    found = []
    for top in SOURCES:
        for path in sorted((ROOT / top).rglob("*")):
            reader = READERS.get(path.suffix)
            if reader is None or "target" in path.relative_to(ROOT).parts or not path.is_file():
                continue
            rel = path.relative_to(ROOT).as_posix()
            found += [(rel, n, line) for n, line in reader(path.read_text(encoding="utf-8"))]
    return found


def _offences(texts: list[tuple[str, int, str]]) -> list[str]:
    bad = []
    for rel, n, line in texts:
        for what, pattern in FORBIDDEN.items():
            if pattern.search(line) and not any(rel == p and s in line for p, s in ALLOWED):
                bad.append(f"{rel}:{n}: {what}: {line.strip()[:160]}")
    return bad


def test_the_patterns_catch_what_they_are_for() -> None:
    samples = [
        "# Tyre enveloping (issue 14): a road-side transformation",
        "// h14 (issue 14): each contact reads its own wheel's grid",
        "/// form measured 9 % slower a cano2024 lane group",
        "// +4 % runs/s on the seed000 lane group",
        "# 1.26x on 2026-12-23",
        "# Each was missed before this stop's changes",
    ]
    assert len(_offences([("x.py", 1, s) for s in samples])) >= len(samples)
    clean = [
        "# a run-time switch in the lane loop stops vectorisation, so it is a const generic",
        "let h10 = s3 - 2.0 * s2 + s; // Hermite basis",
    ]
    assert _offences([("x.rs", 1, s) for s in clean]) == []


def test_no_history_in_code_comments() -> None:
    comments = _comments()
    stale = sorted(f"{p}: {s}" for p, s in ALLOWED if not any(rel == p and s in line for rel, _, line in comments))
    if stale:
        warnings.warn("allow-list entries whose line is gone (delete them): " + "; ".join(stale), stacklevel=1)
    bad = _offences(comments)
    assert not bad, "comments that narrate history (move measurements to docs/ or benches/history.csv):\n" + "\n".join(
        bad
    )


def test_the_rules_reasons_users_read_have_no_history() -> None:
    pytest.importorskip("escooter_rs._core")
    from escooter_rs.diagnosis.rules import Rules

    # The spectral method's rules are a nested section of Rules: describe() lists them as spectral.*.
    reasons = [("Rules." + r["name"], 0, r["reason"]) for r in Rules.describe()]
    history = re.compile(
        r"\b(until|before|since|used to|was|were|got)\b.*\b(faster|slower|changed|raised|lowered)\b|\b[0-9]+ before\b",
        re.I,
    )
    bad = _offences(reasons) + [f"{r}: {t}" for r, _, t in reasons if history.search(t)]
    assert not bad, "reasons shown to users that narrate history:\n" + "\n".join(bad)
