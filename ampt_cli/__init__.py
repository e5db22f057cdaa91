"""ampt: certified pose and assembly-mode tracking of parallel robots from logs."""

__version__ = "0.1.0"
__all__ = ["__version__"]
