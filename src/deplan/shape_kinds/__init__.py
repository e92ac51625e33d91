"""The obstacle shapes, one description per module (:mod:`.base` says what each declares),
listed in :mod:`.registry`: sphere, box, capsule, cylinder, plane, points."""
