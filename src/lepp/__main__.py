"""`python -m lepp`: the `lepp` command."""

from ._cli import main

raise SystemExit(main())
