"""Small copies written as loops: Numba's slice assignment checks for overlap and costs
two to three times as much, which shows in the per-step overhead of the adaptive methods."""

from numba import njit


@njit(cache=True, _nrt=False)
def copy_into(dst, src):
    for k in range(src.shape[0]):
        dst[k] = src[k]


@njit(cache=True, _nrt=False)
def copy_rows(dst, src, rows):
    for j in range(rows):
        for k in range(src.shape[1]):
            dst[j, k] = src[j, k]
