"""Clearance along a motion: the one owner of how motions are sampled for collisions.

* :mod:`~deplan.backends.sweep` -- the certified step sweep inside the cost (grid,
  Lipschitz skipping, pair prefilter), which every backend implements by its rules;
* :mod:`~deplan.collision.path_check` -- the planner's final check of a whole path;
* :mod:`~deplan.collision.clearance` -- clearances sampled along a path for figures,
  the viewer and the whole-path search.

The validator (:mod:`deplan.validate`) deliberately shares none of this code.
"""
