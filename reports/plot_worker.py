"""Worker process for reports.plots.draw_plots: ``python -m reports.plot_worker`` reads a JSON
list of (series, path, ssim_min) jobs on stdin and writes a JSON list of booleans on stdout.
(A module of its own, not imported by the package, so ``-m`` runs it cleanly.)"""
import sys

from reports.plots import main

if __name__ == "__main__":
    sys.exit(main())
