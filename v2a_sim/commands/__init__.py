"""Subcommands of ``v2a``: each module defines ``register(subparsers)``."""
