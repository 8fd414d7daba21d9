"""Monte Carlo campaign of waverider closed loops on Dask: a thin wrapper over
`python -m waverider.campaign` (same arguments and outputs; see that package for the sampling, the
verdict rule, the spec in examples/campaigns/, the results and --resume).

usage: python examples/monte_carlo.py [--spec FILE] [--runs N] [--workers K | --scheduler ADDR] [--seed S]
       [--controllers A,B] [--scenario regulate|track] [--duration S] [--out DIR] [--resume] [--run-timeout S] [--quiet]
"""
from waverider.campaign import main

if __name__ == "__main__":
    main()
