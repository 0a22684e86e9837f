import sys

from .cli import main

# The guard matters: dask's worker processes start by importing the main module.
if __name__ == "__main__":
    sys.exit(main())
