"""The package's version, on its own so that the modules that record it (provenance, study
identities) need not import the package's top level, which loads the Python API."""

__version__ = "0.1.0"
