"""Configuration: the scenario (robot, start, goal, obstacles, planner options), read from
TOML or a dict and written back from one schema (:mod:`deplan.schema`).

Nothing here imports an algorithm: options are data, validated on construction.
"""
