"""Optimisers over a box that know nothing about robots: DE/rand/1/bin
(:mod:`~deplan.optimize.de`), a common result type (:mod:`~deplan.optimize.result`) and
adapters for scipy, pymoo and cma (:mod:`~deplan.optimize.adapters`)."""
