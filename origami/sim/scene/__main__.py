"""``python -m origami.sim.scene [--check]``: regenerate docs/scene.md and the JSON Schema."""

import sys

from origami.sim.scene.docs import main

if __name__ == "__main__":
    sys.exit(main())
