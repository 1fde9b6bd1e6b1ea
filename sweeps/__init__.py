"""Benchmark sweeps: a grid of training seeds x algorithms x scenarios, then every trained
model and reference controller on the same held-out test episodes, on Ray (``sweep.py``).

- :mod:`sweeps.options`: the options of ``sweep.py``'s commands;
- :mod:`sweeps.suite`: suite files, checked before any work, resolved into specs;
- :mod:`sweeps.layout`: a sweep folder's and its report's file names, task records;
- :mod:`sweeps.folder`: what ``sweep.py`` may write where (its own folder, a summary
  folder, stale results) and the folder's run history;
- :mod:`sweeps.jobs`: one trial, one evaluation (in a Ray worker or in-process);
- :mod:`sweeps.runner`: the loopback-only local Ray instance, tasks, retries, failures;
- :mod:`sweeps.status`, :mod:`sweeps.cost`: what a sweep folder says, what is left, in time;
- :mod:`sweeps.statistics`, :mod:`sweeps.report`: rliable statistics and the report's files;
  :mod:`sweeps.tables`, :mod:`sweeps.figures`, :mod:`sweeps.flights`,
  :mod:`sweeps.html_report`: its tables and report.md, its figures, its pictures of flight,
  report.html.
"""
