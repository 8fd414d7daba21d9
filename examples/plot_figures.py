"""Figs. 5-9 of the seed paper from the closed-loop CSVs in DIR: a thin wrapper over
`python -m waverider.plots` (waverider.plots.main).

Usage: python plot_figures.py DIR
"""
import sys

from waverider.plots import main

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_figures.py DIR")
    main(sys.argv[1])
