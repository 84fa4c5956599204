"""Errors and rejections.

A :class:`Rejection` is an object turned away on purpose (the repair changed the shape too much,
the file holds no triangles, ...): the stage writes a store whose status says so, and every later
stage passes the rejection on, so the run finishes and the report lists it.

A :class:`StageError` is a failure that must stop this object's job loudly (a file that no longer
matches its manifest sha256, a broken config). Both name the object, the stage and the reason.

An :class:`InputError` (and its kind :class:`ConfigError`, a config or spec that breaks its
schema) is something the user gave that cannot be used as it is. Library code raises these and
never exits; only ``cli.py`` turns them into a message and an exit code.
"""

from __future__ import annotations


class GraspFactoryError(Exception):
    """Base class of the package's errors."""


class StageError(GraspFactoryError):
    """A loud failure of one object in one stage."""

    def __init__(self, object_id: str, stage: str, reason: str):
        self.object_id = object_id
        self.stage = stage
        self.reason = reason
        super().__init__(f"[{stage}] object {object_id!r}: {reason}")


class InputError(GraspFactoryError, ValueError):
    """A file or argument given by the user that cannot be used as it is (a grasp file's shapes,
    widths the gripper cannot open to, a mesh without units): the command says why and stops."""


class ConfigError(InputError):
    """A config file, gripper spec or manifest row that breaks its schema. The message is one
    line: the key and the constraint it breaks (``errors`` holds every violation found)."""

    def __init__(self, message: str, errors: list[str] | None = None):
        self.errors = errors or [message]
        super().__init__(message)


class Rejection(GraspFactoryError):
    """An object rejected on purpose by a stage; recorded, not raised past the stage."""

    def __init__(self, object_id: str, stage: str, reason: str, record: dict | None = None):
        self.object_id = object_id
        self.stage = stage
        self.reason = reason
        self.record = record or {}
        super().__init__(f"[{stage}] object {object_id!r} rejected: {reason}")
