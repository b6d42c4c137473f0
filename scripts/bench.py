#!/usr/bin/env python3
"""Benchmark mmdyn's simulation path (same as ``mmdyn bench``).

    python scripts/bench.py [omni|diff|diff-5ms ...] [--repeat 3] [--json bench.json]

Prints per-step costs of (a) a straightforward numpy loop, (b) mmdyn's simulation path and
(c) the bare Pinocchio calls a step needs, and the ratios b/a and b/c (one run, medians).
"""

import sys

from mmdyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
