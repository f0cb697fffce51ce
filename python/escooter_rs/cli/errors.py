"""Error messages in the command line's terms: options, not Python parameter names.

The library names the parameter it refuses (``ParameterError.parameter``, also in
backticks in the message). Here each name is mapped to the option the user typed
(``n_realisations`` -> ``--realisations``), through the command's own options and
a short table of names that differ, and numpy reprs (``np.float64(0.1)``) become
plain numbers.
"""

from __future__ import annotations

import argparse
import re

__all__ = ["user_message", "PARAMETER_TO_DEST"]

#: Library parameter -> argparse dest, where the option's name differs from the parameter's.
PARAMETER_TO_DEST = {
    "n_realisations": "realisations",
    "speeds_kmh": "speed_kmh",
    "front_start_x_m": "start_x_m",
    "n_threads": "threads",
    "table8_realisations": "table8_realisations",
    "only": "only",
    "out_dir": "out_dir",
    "model": "model",
}

_NUMPY_REPR = re.compile(r"np\.(?:float|int|uint|bool_?)\d*\(([^()]*)\)")


def _options_of(parser: argparse.ArgumentParser, command: str | None) -> dict[str, str]:
    """Dest -> the option string a user types (the longest, e.g. ``--realisations``)."""
    out: dict[str, str] = {}
    parsers = [parser]
    for action in parser._actions:  # noqa: SLF001 - argparse has no public accessor
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:  # noqa: SLF001
            parsers.append(action.choices[command])
    for p in parsers:
        for action in p._actions:  # noqa: SLF001
            if action.option_strings:
                out[action.dest] = max(action.option_strings, key=len)
            elif action.dest not in ("help", "command"):
                out[action.dest] = action.metavar if isinstance(action.metavar, str) else action.dest.upper()
    return out


def user_message(error: Exception, parser: argparse.ArgumentParser, args: argparse.Namespace) -> str:
    """``error``'s message with Python parameter names replaced by the command's options."""
    msg = _NUMPY_REPR.sub(r"\1", str(error))
    options = _options_of(parser, getattr(args, "command", None))
    names = set(options) | set(PARAMETER_TO_DEST)
    # Longest names first, so `speed_kmh` does not eat into `speeds_kmh`.
    for name in sorted(names, key=len, reverse=True):
        option = options.get(PARAMETER_TO_DEST.get(name, name))
        if option is None:
            continue
        msg = msg.replace(f"invalid parameter `{name}`", f"invalid {option}")
        msg = msg.replace(f"`{name}`", option)
    return msg
