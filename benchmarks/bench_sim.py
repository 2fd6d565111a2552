"""Speed of one execution and agreement with a fine reference: `python benchmarks/bench_sim.py`
(= `tasktune bench sim`; writes benchmarks/results/sim.json)."""

import sys

from tasktune.console import main

if __name__ == "__main__":
    sys.exit(main(["bench", "sim", *sys.argv[1:]]))
