"""What this machine can give a run: its memory now, and a byte count as a person reads it.
Shared by the run's budget (``execution.budget``) and the rotor model's (``rotors.model_size``)."""

from __future__ import annotations

import os

MEMORY_SHARE = 0.8  # of the memory available when the run starts
PROCESS_BYTES = 300 * 2**20  # numpy, numba, h5py and the compiled kernel, per process


def gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**28 else f"{n / 2**20:.0f} MiB"


def available_memory() -> int:
    """Bytes of memory available now (Linux: MemAvailable; elsewhere physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
