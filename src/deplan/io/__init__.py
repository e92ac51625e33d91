"""Plan files: the plan JSON contract and CSV (:mod:`~deplan.io.plan_file`)."""
