"""HDF5 files: run files (``runfile``), map files (``mapfile``) and what every file records
about how it was produced (``provenance``)."""
