"""Exceptions the rig reports as one line. Messages name the field (or file), the value
and what is allowed (or what failed)."""


class RigError(ValueError):
    """Something the rig refuses or cannot do, reported as one line (the CLI exits 2, a
    node logs it and keeps running). Raise a subclass: `ConfigError` for bad input,
    `StorageError` for a file the rig could not read or write."""


class ConfigError(RigError):
    """Bad input: a configuration file, parameter or value that does not satisfy its
    schema."""


class StorageError(RigError):
    """A file or folder could not be read or written (disk full, permissions, a folder
    that vanished): not the user's input, but reported the same way, with the path and
    the system's reason."""
