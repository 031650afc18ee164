"""pyoptc's version, in a module of its own so that the CLI and the package read it without importing
each other; it must not import anything."""
__version__ = "0.1.0"
