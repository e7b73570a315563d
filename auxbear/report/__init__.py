"""Figures from results files: the only package that imports matplotlib."""
