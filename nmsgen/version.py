"""nmsgen's version (recorded in generated modules and output manifests)."""
__version__ = "0.1.0"
