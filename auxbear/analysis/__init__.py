"""From a trajectory's accumulators and history to numbers: ``metrics`` (peak force, contact
fraction, orbit harmonics, ...) and ``classify`` (the outcome class of MODEL.md's table)."""
