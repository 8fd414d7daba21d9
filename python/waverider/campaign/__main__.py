"""``python -m waverider.campaign``: the campaign's command line (see the package docstring)."""
from waverider.campaign.cli import main

if __name__ == "__main__":
    # argparse names the program after sys.argv[0], here .../campaign/__main__.py: the name it had
    # when the campaign was one module keeps the usage and error lines as they were.
    main(prog="campaign.py")
