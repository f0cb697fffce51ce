"""Byte-level damage of valid files: the hypothesis strategy of the readers' fuzz tests.

A drawn example is one of the seed files with one to six mutations applied in turn: a byte
replaced, one to four bytes inserted, one to eight deleted, the rest of the file cut off, or a
line written twice. The readers must turn any of them into a result or a clean error.
"""

from __future__ import annotations

from hypothesis import strategies as st


@st.composite
def mutated(draw: st.DrawFn, seeds: dict[str, bytes]) -> tuple[str, bytes]:
    """(seed name, damaged bytes) drawn from ``seeds`` (name -> the valid file's bytes)."""
    name = draw(st.sampled_from(sorted(seeds)))
    data = bytearray(seeds[name])
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "dup_line"]))
        if not data:
            break
        i = draw(st.integers(0, len(data) - 1))
        if op == "flip":
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=4))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 8))]
        elif op == "truncate":
            del data[i:]
        else:
            j = data.find(b"\n", i)
            k = data.rfind(b"\n", 0, i)
            if j > 0:
                data[j + 1 : j + 1] = data[k + 1 : j + 1]
    return name, bytes(data)
