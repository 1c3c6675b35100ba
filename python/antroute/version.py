"""The package's version, one place for the CLI, the server and the reproduction report."""

__version__ = "0.1.0"
