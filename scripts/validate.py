#!/usr/bin/env python3
"""Validate mmdyn against the papers' closed-form appendices (same as ``mmdyn validate``).

    python scripts/validate.py [diff|omni ...] [--samples 1000] [--out validation]

Writes validation/validation.md (for people) and validation/validation.json (for programs).
"""

import sys

from mmdyn.cli import main

if __name__ == "__main__":
    sys.exit(main(["validate", *sys.argv[1:]]))
