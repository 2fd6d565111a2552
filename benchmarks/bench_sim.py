"""Speed of one execution and agreement with a fine reference: `python benchmarks/bench_sim.py`.

Same as `tasktune bench sim`; writes benchmarks/results/sim.json.
"""

import json
from pathlib import Path

from tasktune.bench.sim_speed import run_sim_benchmark

if __name__ == "__main__":
    report = run_sim_benchmark()
    out = Path(__file__).parent / "results" / "sim.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    print(report["markdown"])
