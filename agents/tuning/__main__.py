"""``python -m agents.tuning`` (:mod:`agents.tuning.cli`)."""

from agents.tuning.cli import main

raise SystemExit(main())
