"""Execution (``auxbear.run`` is the API function, hence the name): one case (``simulate``), many cases on a process pool or Dask (``executors``,
``cluster``), studies and maps end to end (``pipeline``), the map grid and its refinement
(``maps``), crash-safe batches (``checkpoint``) and Ctrl-C handling (``interrupt``).
Progress is reported through callbacks; drawing a bar is the CLI's business."""
