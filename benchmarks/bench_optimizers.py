"""Table 3, reproduced and extended: `python benchmarks/bench_optimizers.py` (= `tasktune bench optimizers`)."""

import sys

from tasktune.console import main

if __name__ == "__main__":
    sys.exit(main(["bench", "optimizers", *sys.argv[1:]]))
