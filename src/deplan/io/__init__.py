"""Plan files: the plan JSON contract and CSV; written by :mod:`~deplan.io.plan_writer`, read by
:mod:`~deplan.io.plan_reader` into a :class:`~deplan.io.plan_record.PlanFile`
(:mod:`~deplan.io.plan_file` is their public face)."""
