"""Running an experiment's tasks on Ray, for both experiment drivers (:mod:`sweeps` and
:mod:`tuning`): a local instance bound to 127.0.0.1, or a cluster joined by address; tasks
of one CPU each, retried when their worker dies (:mod:`cluster.instance`)."""
