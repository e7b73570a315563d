"""Rotor systems beyond the paper's point mass: descriptions (``description``), their
matrices (``assembly``, ``reduction``), the kernel-ready model (``model``), cases on them
(``resolve``), trajectories and per-bearing metrics (``simulate``), the linearised rotor
(``linearised``) and ``auxbear modes`` (``campbell``)."""
