"""One root exception for everything the project reports as bad input."""
from __future__ import annotations


class V2AError(Exception):
    """Bad input or an impossible request; the message is one line for the user."""


class CatalogueError(V2AError):
    """The catalogue or an object's attributes are wrong."""


class SceneError(V2AError):
    """A scene file cannot be read or is not a V2A / SHOP-VRB / MuBlE scene."""


class ParseError(V2AError):
    """A plan token is not in the plan language; names the token and its position."""

    def __init__(self, message: str, token: str = "", position: int = -1):
        super().__init__(message)
        self.token = token
        self.position = position


class TaskError(V2AError):
    """Unknown task, wrong targets or parameters."""


def choices(values) -> str:
    """Format valid choices for an error message."""
    return ", ".join(str(v) for v in values)
