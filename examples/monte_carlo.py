"""Monte Carlo campaign of waverider closed loops on Dask: a thin wrapper over
`python -m waverider.campaign` (same arguments and outputs; see that module for the sampling, the
verdict rule and the results).

usage: python examples/monte_carlo.py [--runs N] [--workers K | --scheduler ADDR] [--seed S] [--out DIR]
"""
from waverider.campaign import main

if __name__ == "__main__":
    main()
