"""The ``v2a`` command line. Each module in ``v2a_sim/commands`` registers its
subcommands with ``register(subparsers)``; a new command is a new module.

Every command exits 0 on success and 2 on bad input, printing one line that
says what was wrong; no traceback reaches the user for bad input.
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import pkgutil
import sys

from engine.errors import V2AError


class UsageError(V2AError):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        raise UsageError(f"{self.prog}: {message}")


def build() -> argparse.ArgumentParser:
    p = Parser(prog="v2a", description="V2A-Sim: plan, check, generate, evaluate, render, roll out.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    from . import commands
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        importlib.import_module(f"{commands.__name__}.{info.name}").register(sub)
    return p


def main(argv=None) -> int:
    try:
        args = build().parse_args(argv)
        return int(args.func(args) or 0)
    except V2AError as exc:
        print(f"v2a: error: {_line(exc)}", file=sys.stderr)
        return 2
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        print(f"v2a: error: {_line(exc)}", file=sys.stderr)
        return 2
    except RecursionError:
        print("v2a: error: an input is nested too deeply", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("v2a: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: still one line (V2A_TRACEBACK=1 shows the traceback)
        if os.environ.get("V2A_TRACEBACK"):
            raise
        print(f"v2a: internal error: {type(exc).__name__}: {_line(exc)} (please report it; "
              f"V2A_TRACEBACK=1 shows where)", file=sys.stderr)
        return 1


def _line(exc) -> str:
    """An error as one line (the contract: one line, never a traceback), at most 500 characters."""
    text = " ".join(str(exc).split())
    return text if len(text) <= 500 else text[:497] + "..."


if __name__ == "__main__":
    sys.exit(main())
