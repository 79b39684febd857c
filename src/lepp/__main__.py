"""`python -m lepp`: the `lepp` command."""

from .cli import main

raise SystemExit(main())
