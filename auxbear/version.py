"""The package's version, on its own so that the modules that record it (provenance, study
identities) need not import the package's top level, which loads the Python API.

It comes from the git tag the package was built or installed from (setuptools-scm writes
``_version.py`` then): ``v0.1.0`` gives ``0.1.0``, a commit after it ``0.1.1.devN+g<hash>``.
An editable install keeps the version it was installed at; the commit a file was written by
is recorded beside it (``store.provenance.git_commit``)."""

try:
    from auxbear._version import __version__
except ImportError:  # a source tree neither built nor installed: nothing says which
    __version__ = "0+unknown"
