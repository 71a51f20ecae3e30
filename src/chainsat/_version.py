"""The package's version string (read by the build and by the NetCDF writer)."""

__version__ = "0.1.0"
